// Where the front end's plotting scripts are (plot_run.py, plot_compare.py,
// plot_study.py): io/ writes results but knows no path, the tools pass an io::Plotter.
// Looked up in order:
//   1. $CEFC_SCRIPTS_DIR/<name>                  (an explicit override)
//   2. <directory of the cefc executable>/<name>
//   3. <that directory>/../share/cefc/scripts/<name>  (an installed cefc, cmake/install.cmake)
//   4. <source tree>/tools/<name>                (a build tree; fixed at configure time)
// The first that exists wins; if none does, (4) is returned and the plot fails with
// "can't open file" in its log (a warning: results stay valid). Python: CEFC_PY (CMake).
#pragma once

#include <string>

#include "io/results.hpp"

namespace cefc::tools {

/// The plotter for script `name` (e.g. "plot_run.py").
io::Plotter plotter(const std::string& name);

}  // namespace cefc::tools
