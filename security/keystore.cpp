#include "security/keystore.hpp"

#include <sys/stat.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "runtime/files.hpp"
#include "security/pki.hpp"

namespace cefc::security {
namespace fs = std::filesystem;
namespace {

struct Layout {
  fs::path root;
  fs::path id_ca() const { return root / "public" / "identity_ca.cert.pem"; }
  fs::path perm_ca() const { return root / "public" / "permissions_ca.cert.pem"; }
  fs::path id_ca_key() const { return root / "private" / "identity_ca.key.pem"; }
  fs::path perm_ca_key() const { return root / "private" / "permissions_ca.key.pem"; }
  fs::path governance_xml() const { return root / "enclaves" / "governance.xml"; }
  fs::path governance() const { return root / "enclaves" / "governance.p7s"; }
  fs::path enclave(const std::string& name) const { return root / "enclaves" / name; }
};

void mkdirs(const fs::path& p, fs::perms perms) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw std::runtime_error("cefc keys: cannot create " + p.string() + ": " + ec.message());
  fs::permissions(p, perms, ec);
}

void write_text(const fs::path& p, const std::string& text) {
  try {
    runtime::write_file_atomic(p, text);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("cefc keys: ") + e.what());
  }
}

void copy_in(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) throw std::runtime_error("cefc keys: cannot copy " + from.string() + " to " + to.string() + ": " + ec.message());
}

Layout layout(const fs::path& dir) { return Layout{fs::absolute(dir).lexically_normal()}; }

}  // namespace

bool is_keystore(const fs::path& dir) {
  const Layout l = layout(dir);
  for (const auto& p : {l.id_ca(), l.perm_ca(), l.id_ca_key(), l.perm_ca_key(), l.governance()}) {
    if (!fs::is_regular_file(p)) return false;
  }
  return true;
}

void init_keystore(const fs::path& dir, const InitOptions& o) {
  const Layout l = layout(dir);
  if (is_keystore(dir) && !o.force) {
    throw std::runtime_error("cefc keys: " + l.root.string() +
                             " already holds a keystore (use --force to replace its CAs; every "
                             "enclave must then be issued again)");
  }
  mkdirs(l.root / "public", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                fs::perms::others_read | fs::perms::others_exec);
  mkdirs(l.root / "private", fs::perms::owner_all);
  mkdirs(l.root / "enclaves", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  const Validity v = Validity::days_from_now(o.ca_days);
  write_new_key(l.id_ca_key());
  write_ca_certificate(l.id_ca_key(), Subject{"cefc identity CA"}, v, l.id_ca());
  write_new_key(l.perm_ca_key());
  write_ca_certificate(l.perm_ca_key(), Subject{"cefc permissions CA"}, v, l.perm_ca());
  const std::string gov = governance_xml(o.data);
  write_text(l.governance_xml(), gov);
  write_signed_document(gov, l.perm_ca(), l.perm_ca_key(), l.governance());
  std::ostringstream meta;
  meta << "{\n  \"layout\": \"sros2-like (docs/security.md)\",\n  \"data_protection\": \"" << to_string(o.data)
       << "\",\n  \"ca_not_after\": \"" << xml_datetime(v.not_after) << "\"\n}\n";
  write_text(l.root / "keystore.json", meta.str());
}

void issue_enclave(const fs::path& dir, const Enclave& e, const IssueOptions& o) {
  const Layout l = layout(dir);
  if (!is_keystore(dir)) {
    throw std::runtime_error("cefc keys: " + l.root.string() + " is not a keystore (run cefc keys init " +
                             l.root.string() + " first)");
  }
  if (!(o.validity.not_after > o.validity.not_before)) {
    throw std::invalid_argument("cefc keys: validity not_after (" + xml_datetime(o.validity.not_after) +
                                ") must be after not_before (" + xml_datetime(o.validity.not_before) + ")");
  }
  const fs::path d = l.enclave(e.name);
  mkdirs(d, fs::perms::owner_all);
  const fs::path key = d / "key.pem", cert = d / "cert.pem";
  if (o.permissions_only) {
    if (!fs::is_regular_file(key) || !fs::is_regular_file(cert)) {
      throw std::runtime_error("cefc keys: " + d.string() + " has no identity yet (issue it without --permissions-only)");
    }
  } else {
    if (o.new_key || !fs::is_regular_file(key)) write_new_key(key);
    write_issued_certificate(key, e.subject(), o.validity, l.id_ca(), l.id_ca_key(), cert);
  }
  const std::string perm = permissions_xml(e, o.validity);
  write_text(d / "permissions.xml", perm);
  write_signed_document(perm, l.perm_ca(), l.perm_ca_key(), d / "permissions.p7s");
  copy_in(l.governance(), d / "governance.p7s");
  copy_in(l.id_ca(), d / "identity_ca.cert.pem");
  copy_in(l.perm_ca(), d / "permissions_ca.cert.pem");
}

fs::path enclave_dir(const fs::path& dir, const std::string& name) { return layout(dir).enclave(name); }

dds::SecurityFiles enclave_files(const fs::path& dir, const std::string& name) {
  const fs::path d = enclave_dir(dir, name);
  dds::SecurityFiles f;
  f.identity_ca = (d / "identity_ca.cert.pem").string();
  f.identity_cert = (d / "cert.pem").string();
  f.private_key = (d / "key.pem").string();
  f.permissions_ca = (d / "permissions_ca.cert.pem").string();
  f.governance = (d / "governance.p7s").string();
  f.permissions = (d / "permissions.p7s").string();
  return f;
}

std::string check_enclave(const fs::path& dir, const std::string& name, std::time_t at) {
  const dds::SecurityFiles f = enclave_files(dir, name);
  try {
    if (!key_matches_certificate(f.private_key, f.identity_cert)) return f.private_key + " does not match " + f.identity_cert;
    if (!certificate_valid(f.identity_cert, f.identity_ca, at)) {
      return f.identity_cert + " is not valid now or not issued by " + f.identity_ca;
    }
    verify_signed_document(f.governance, f.permissions_ca);
    const std::string perm = verify_signed_document(f.permissions, f.permissions_ca);
    const std::string subject = certificate_subject(f.identity_cert);
    if (perm.find("<subject_name>" + subject + "</subject_name>") == std::string::npos) {
      return f.permissions + " has no grant for " + subject;
    }
    const auto nb = perm.find("<not_before>"), na = perm.find("<not_after>");
    if (nb != std::string::npos && na != std::string::npos) {
      const std::string before = perm.substr(nb + 12, 20), after = perm.substr(na + 11, 20);
      const std::string now = xml_datetime(at);
      if (now < before) return f.permissions + " not valid before " + before;
      if (now >= after) return f.permissions + " expired at " + after;
    }
  } catch (const std::exception& ex) {
    return ex.what();
  }
  return {};
}

void make_run_keystore(const fs::path& dir, int n, const InitOptions& init, const IssueOptions& issue) {
  if (n < 1) throw std::invalid_argument("robots = " + std::to_string(n) + " (must be >= 1)");
  init_keystore(dir, init);
  issue_enclave(dir, plant_enclave(), issue);
  issue_enclave(dir, supervisor_enclave(), issue);
  for (int i = 1; i <= n; ++i) issue_enclave(dir, robot_enclave(i), issue);
}

}  // namespace cefc::security
