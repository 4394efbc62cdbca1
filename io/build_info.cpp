#include "io/build_info.hpp"

#ifndef CEFC_GIT_COMMIT
#define CEFC_GIT_COMMIT "unknown"
#endif
#ifndef CEFC_VERSION
#define CEFC_VERSION "0.0.0"
#endif
#ifndef CEFC_PY_PATH
#define CEFC_PY_PATH "/usr/bin/python3"
#endif
#ifndef CEFC_PLOT_SCRIPT
#define CEFC_PLOT_SCRIPT "tools/plot_run.py"
#endif
#ifndef CEFC_COMPARE_SCRIPT
#define CEFC_COMPARE_SCRIPT "tools/plot_compare.py"
#endif

namespace cefc::io {

const char* git_commit() { return CEFC_GIT_COMMIT; }
const char* tool_version() { return CEFC_VERSION; }
const char* python_path() { return CEFC_PY_PATH; }
const char* plot_script() { return CEFC_PLOT_SCRIPT; }
const char* compare_script() { return CEFC_COMPARE_SCRIPT; }

}  // namespace cefc::io
