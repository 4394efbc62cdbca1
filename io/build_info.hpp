// Facts fixed when the project was configured: the commit, the version, where the
// plotting scripts and their Python are. Recorded in every summary.json.
#pragma once

namespace cefc::io {

/// `git rev-parse HEAD` at configure time; "unknown" when not built from a git checkout.
const char* git_commit();
/// The project version (CMake `project(VERSION)`).
const char* tool_version();
/// The Python that runs the plotting scripts (CMake cache variable CEFC_PY).
const char* python_path();
/// tools/plot_run.py in the source tree.
const char* plot_script();
/// tools/plot_compare.py in the source tree.
const char* compare_script();

}  // namespace cefc::io
