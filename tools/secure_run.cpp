#include "tools/secure_run.hpp"

#include <cstdlib>
#include <ctime>
#include <stdexcept>
#include <system_error>

#include "security/keystore.hpp"

namespace cefc::tools {
namespace fs = std::filesystem;

SecureRun::SecureRun(const fs::path& keystore, int n) {
  if (keystore.empty()) {
    const char* tmp = std::getenv("TMPDIR");
    std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/cefc-keystore-XXXXXX";
    if (::mkdtemp(templ.data()) == nullptr) {
      throw std::runtime_error("--secure: cannot create a temporary keystore directory " + templ);
    }
    keystore_ = templ;
    temporary_ = true;
    security::IssueOptions issue;
    issue.validity = security::Validity::days_from_now(1);
    security::make_run_keystore(keystore_, n, security::InitOptions{}, issue);
    return;
  }
  keystore_ = fs::absolute(keystore);
  if (!security::is_keystore(keystore_)) {
    throw std::invalid_argument("--secure = \"" + keystore.string() +
                                "\": not a keystore (make one with: cefc keys all " + keystore.string() + " " +
                                std::to_string(n) + ")");
  }
  const std::time_t now = std::time(nullptr);
  for (int r = -1; r <= n; ++r) {
    const std::string name = r < 0 ? "supervisor" : enclave_of_robot(r);
    const std::string why = security::check_enclave(keystore_, name, now);
    if (!why.empty()) {
      const std::string make = r < 0 ? "supervisor" : r == 0 ? "plant" : "robot " + std::to_string(r);
      throw std::runtime_error("--secure: enclave " + name + " of " + keystore_.string() + ": " + why +
                               " (issue it with: cefc keys " + make + " " + keystore_.string() + ")");
    }
  }
}

SecureRun::~SecureRun() {
  if (!temporary_) return;
  std::error_code ec;
  fs::remove_all(keystore_, ec);
}

std::string SecureRun::enclave_of_robot(int r) { return r == 0 ? "plant" : "robot_" + std::to_string(r); }

fs::path SecureRun::write_config(const dds::ConfigOptions& base, const std::string& enclave,
                                 const fs::path& dir) const {
  dds::ConfigOptions c = base;
  c.security = security::enclave_files(keystore_, enclave);
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path path = dir / (enclave + ".xml");
  dds::write_config_file(path.string(), c);
  return path;
}

}  // namespace cefc::tools
