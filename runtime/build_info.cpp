#include "runtime/build_info.hpp"

#ifndef CEFC_GIT_COMMIT
#define CEFC_GIT_COMMIT "unknown"
#endif
#ifndef CEFC_VERSION
#define CEFC_VERSION "0.0.0"
#endif

namespace cefc::runtime {

const char* git_commit() { return CEFC_GIT_COMMIT; }
const char* tool_version() { return CEFC_VERSION; }

}  // namespace cefc::runtime
