// `cefc run --secure [KEYSTORE]`: the per-process DDS Security configs of a run
// (docs/security.md). Kept out of cmd_run.cpp so any launcher can use it.
//
//   SecureRun s(keystore_or_empty, n);            // "" -> a fresh temporary keystore
//   path xml = s.write_config(cfg, "robot_3", out / "dds");   // DIR/dds/robot_3.xml
//
// With a keystore given, every enclave the run needs (plant, supervisor, robot_1..n) must
// exist and pass check_enclave now, else std::runtime_error names the enclave and the
// cefc keys command that makes it. A temporary keystore (mkdtemp under $TMPDIR or /tmp,
// mode 0700, valid one day) is removed when the SecureRun is destroyed.
#pragma once

#include <filesystem>
#include <string>

#include "dds/config.hpp"

namespace cefc::tools {

class SecureRun {
 public:
  SecureRun(const std::filesystem::path& keystore, int n);
  ~SecureRun();
  SecureRun(const SecureRun&) = delete;
  SecureRun& operator=(const SecureRun&) = delete;

  /// Writes base + enclave's <Security> to dir/<enclave>.xml and returns that path.
  std::filesystem::path write_config(const dds::ConfigOptions& base, const std::string& enclave,
                                     const std::filesystem::path& dir) const;
  /// The enclave of robot r of a run: 0 -> "plant", i -> "robot_<i>".
  static std::string enclave_of_robot(int r);
  const std::filesystem::path& keystore() const { return keystore_; }
  bool temporary() const { return temporary_; }

 private:
  std::filesystem::path keystore_;
  bool temporary_ = false;
};

}  // namespace cefc::tools
