#include "io/incarnations.hpp"

#include <array>
#include <stdexcept>
#include <system_error>

namespace cefc::io {

namespace fs = std::filesystem;

std::string incarnation_file(const std::string& file, int k) {
  const auto dot = file.rfind('.');
  return file.substr(0, dot) + ".run" + std::to_string(k) + (dot == std::string::npos ? "" : file.substr(dot));
}

int set_aside_earlier(const fs::path& out, int robot) {
  const std::array<std::string, 2> files{"robot_" + std::to_string(robot) + ".csv",
                                         "agent_" + std::to_string(robot) + ".json"};
  std::error_code e;
  bool any = false;
  for (const auto& f : files) any = any || fs::exists(out / f, e);
  if (!any) return 0;
  int k = 1;
  const auto taken = [&](int j) {
    for (const auto& f : files) {
      if (fs::exists(out / incarnation_file(f, j), e)) return true;
    }
    return false;
  };
  while (taken(k)) ++k;
  for (const auto& f : files) {
    if (!fs::exists(out / f, e)) continue;
    fs::rename(out / f, out / incarnation_file(f, k), e);
    if (e) {
      throw std::runtime_error("cannot move " + (out / f).string() + " to " +
                               (out / incarnation_file(f, k)).string() + ": " + e.message());
    }
  }
  return k;
}

}  // namespace cefc::io
