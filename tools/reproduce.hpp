// `cefc reproduce`: the paper's cases, its figures, and every claim checked by a sweep.
#pragma once

#include <filesystem>

namespace cefc::tools {

struct ReproduceOptions {
  std::filesystem::path out = "results/reproduce";
  bool figures = true;
  bool quiet = false;
};

/// Runs everything and writes OUT/reproduce.md, OUT/reproduce.json, OUT/cases/<case>/
/// (the `cefc sim` outputs of each paper case) and OUT/fig5_6, fig7, fig8 (overlays).
/// Returns 0, or 1 when a run failed.
int run_reproduce(const ReproduceOptions& opt);

}  // namespace cefc::tools
