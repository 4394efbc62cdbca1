#include "tools/scripts.hpp"

#include <cstdlib>
#include <filesystem>

#include "runtime/supervisor.hpp"

#ifndef CEFC_TOOLS_SOURCE_DIR
#define CEFC_TOOLS_SOURCE_DIR "tools"
#endif
#ifndef CEFC_PY_PATH
#define CEFC_PY_PATH "/usr/bin/python3"
#endif

namespace cefc::tools {

namespace fs = std::filesystem;

io::Plotter plotter(const std::string& name) {
  std::error_code ec;
  if (const char* d = std::getenv("CEFC_SCRIPTS_DIR"); d != nullptr && *d != '\0') {
    if (fs::is_regular_file(fs::path(d) / name, ec)) return {CEFC_PY_PATH, (fs::path(d) / name).string()};
  }
  const fs::path self = runtime::self_exe_dir();
  if (!self.empty()) {
    for (const fs::path& c : {self / name, self / ".." / "share" / "cefc" / "scripts" / name}) {
      if (fs::is_regular_file(c, ec)) return {CEFC_PY_PATH, c.lexically_normal().string()};
    }
  }
  return {CEFC_PY_PATH, (fs::path(CEFC_TOOLS_SOURCE_DIR) / name).string()};
}

}  // namespace cefc::tools
