// A DDS Security keystore on disk, laid out like ROS 2's SROS2 (`ros2 security
// create_keystore / create_enclave / create_permission`), docs/security.md:
//
//   DIR/public/identity_ca.cert.pem, permissions_ca.cert.pem     the two CA certificates
//   DIR/private/identity_ca.key.pem, permissions_ca.key.pem      their keys (dir 0700)
//   DIR/enclaves/governance.xml, governance.p7s                  governance, signed
//   DIR/enclaves/<name>/key.pem cert.pem                         the process's identity
//                       permissions.xml permissions.p7s          its permissions, signed
//                       governance.p7s identity_ca.cert.pem      copies: an enclave
//                       permissions_ca.cert.pem                  directory is self-contained
//   DIR/keystore.json                                            what init chose
//
// An enclave directory holds everything one process needs and no CA key, so it is what a
// host (or a container) gets. Issuing again re-signs (re-issue): a new certificate and
// permissions with the new window, the same key unless new_key.
//
// Errors: std::invalid_argument for bad names or windows; std::runtime_error naming the
// file for anything on disk or in OpenSSL.
#pragma once

#include <filesystem>
#include <string>

#include "dds/config.hpp"
#include "security/policy.hpp"

namespace cefc::security {

struct InitOptions {
  double ca_days = 3650;                         ///< CA certificates' validity [days]
  DataProtection data = DataProtection::kEncrypt;
  bool force = false;                            ///< replace an existing keystore's CAs
};

struct IssueOptions {
  Validity validity = Validity::days_from_now(365);  ///< certificate and permissions window
  bool new_key = false;          ///< a fresh key even if the enclave has one
  bool permissions_only = false; ///< re-sign the permissions only (identity kept)
};

/// Creates (or, with force, replaces) the CAs and the signed governance in dir.
/// Throws std::runtime_error if dir already holds a keystore and !force.
void init_keystore(const std::filesystem::path& dir, const InitOptions& o);

/// True if dir has the CA certificates and keys of init_keystore.
bool is_keystore(const std::filesystem::path& dir);

/// Writes (or re-issues) e's enclave. Throws std::runtime_error if dir is no keystore.
void issue_enclave(const std::filesystem::path& dir, const Enclave& e, const IssueOptions& o);

/// The directory of enclave `name` in keystore dir (dir/enclaves/name, absolute; not
/// checked): all a host needs of the keystore to run as that enclave.
std::filesystem::path enclave_dir(const std::filesystem::path& dir, const std::string& name);

/// The Cyclone config files of enclave `name` (absolute paths; not checked).
dds::SecurityFiles enclave_files(const std::filesystem::path& dir, const std::string& name);

/// Checks enclave `name` at time `at`: key matches certificate, certificate issued by the
/// identity CA and valid, governance and permissions signed by the permissions CA, the
/// permissions' subject is the certificate's. Returns "" when all hold, else what fails.
std::string check_enclave(const std::filesystem::path& dir, const std::string& name, std::time_t at);

/// A fresh keystore for a run with robots 1..n: init, plant, supervisor, robot_1..robot_n.
void make_run_keystore(const std::filesystem::path& dir, int n, const InitOptions& init,
                       const IssueOptions& issue);

}  // namespace cefc::security
