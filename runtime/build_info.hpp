// Facts fixed when the project was configured: the commit and the version, recorded in
// every summary.json and printed by every program's --version. (Where the plotting
// scripts are is the caller's business: tools/scripts.hpp.)
#pragma once

namespace cefc::runtime {

/// `git rev-parse HEAD` at configure time; "unknown" when not built from a git checkout.
const char* git_commit();
/// The project version (CMake `project(VERSION)`).
const char* tool_version();

}  // namespace cefc::runtime
