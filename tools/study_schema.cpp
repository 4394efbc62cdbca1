// The study file's key table and docs/reference/study.md generated from it. Contract in
// tools/study_schema.hpp.
#include "tools/study_schema.hpp"

#include <sstream>

namespace cefc::tools::study_schema {

const std::vector<Key>& keys() {
  static const std::vector<Key> k{
      {"title", Type::kString, false, "one line of text",
       "Shown at the top of report.md (default: the study file's name)"},
      {"base", Type::kString, true, "a scenario file that exists",
       "The scenario every run starts from, relative to the study file, else to the current directory"},
      {"set", Type::kSetMap, false, "{scenario.key: value, ...}; each as `--set` takes it (docs/scenario.md)",
       "Overrides applied to every run, before the cases' and the grid's"},
      {"grid", Type::kGridMap, false, "{scenario.key: [value, ...], ...}",
       "Swept keys: the runs are the cross product, in the order written, the last key fastest. A key with "
       "more than one value is an axis of the report and the figures, except `seed`, whose runs are "
       "repeats (averaged: mean, min and max); a key with one value is a constant"},
      {"grid.<key>", Type::kValueList, false, "a non-empty list, no value twice; each valid for <key>",
       "The values of one swept scenario key, as `--set` takes them (`law.q: [1, 5]`, `chain.n: [2, 10]`)"},
      {"grid.netem.<name>", Type::kValueList, false,
       "a non-empty list of strings (netem spec fragments, \"\" for none), no value twice",
       "netem spec fragments: every netem.* value of a run is joined with spaces (in grid order) and "
       "appended to the run's network.default (`netem.delay: [\"\", \"delay 20ms\"]`)"},
      {"cases", Type::kCases, false, "a list of cases, or a map {dimension: [case, ...], ...}",
       "Named override sets, crossed with the grid (cases outermost, in order). A plain list is the "
       "dimension `case`; a map gives each dimension its own name (a runs.csv column). The last "
       "dimension is the series of the report and figures (a line or a panel per case), the others "
       "make groups (a section and figures per combination). Without cases the series is the law (one "
       "series, \"all runs\", when the law varies along the grid)"},
      {"cases[]", Type::kString, false, "{name, set, base}", "One case"},
      {"cases[].name", Type::kString, true, "text, unique in its list",
       "The case's name in run keys, runs.csv, report.md and figures"},
      {"cases[].set", Type::kSetMap, false, "{scenario.key: value, ...}",
       "The case's overrides, applied after the study's `set`"},
      {"cases[].base", Type::kString, false, "a scenario file that exists",
       "Replaces the study's base for this case's runs (relative as `base`)"},
  };
  return k;
}

const Key* find(std::string_view path) {
  for (const auto& k : keys()) {
    if (path == k.key) return &k;
  }
  return nullptr;
}

std::vector<std::string> children(std::string_view parent) {
  std::vector<std::string> out;
  for (const auto& k : keys()) {
    const std::string_view key = k.key;
    if (parent.empty()) {
      if (key.find('.') == std::string_view::npos && key.find('[') == std::string_view::npos) out.emplace_back(key);
    } else if (key.size() > parent.size() + 1 && key.substr(0, parent.size()) == parent &&
               key[parent.size()] == '.' && key.find('.', parent.size() + 1) == std::string_view::npos) {
      out.emplace_back(key.substr(parent.size() + 1));
    }
  }
  return out;
}

std::string allowed_children(std::string_view parent) {
  std::string s;
  for (const auto& c : children(parent)) s += (s.empty() ? "" : ", ") + c;
  return s;
}

const std::vector<Column>& metric_columns() {
  static const std::vector<Column> c{
      {"law_label", "the run's law and gains (\"coupled q=5\")"},
      {"n", "robots after robot 0"},
      {"network", "the effective network.default spec (netem fragments joined)"},
      {"silent_after", "fallback.silent_after [periods]"},
      {"formation_time_s", "formation completion time [s]; empty when the formation never completed"},
      {"leader_iae", "leader IAE, sum |e_1| dt [m s]"},
      {"leader_rms", "leader RMS error [m]"},
      {"leader_max_error", "max |e_1| [m]"},
      {"max_follower_error", "max |e_i| over the followers i >= 2 [m]"},
      {"final_max_error", "max final |e_i| over robots 1..n [m]"},
      {"converged", "1 when the formation completed, the leader ended within the threshold and all was finite"},
      {"finite", "1 when no value was non-finite"},
      {"steps", "control steps run"},
      {"hold_steps", "robot-steps held because the predecessor was silent"},
      {"tail_steps", "robot-steps run as the tail because the follower was silent"},
      {"nonfinite_steps", "law calls that rejected non-finite input"},
      {"samples_sent", "samples (packets with --distributed packet) sent over every link"},
      {"samples_delivered", "of those, delivered"},
      {"wall_ms", "wall-clock time of the run [ms]"},
      {"bound_leader_on_reference_s", "lower bound on the formation time, leader on the reference [s] (core/bounds.hpp)"},
      {"bound_chain_free_s", "lower bound, chain free to meet [s]"},
      {"ratio_leader_on_reference", "formation time / bound_leader_on_reference_s (converged runs)"},
      {"ratio_chain_free", "formation time / bound_chain_free_s (converged runs)"},
  };
  return c;
}

namespace {

const char* type_name(Type t) {
  switch (t) {
    case Type::kString: return "text";
    case Type::kSetMap: return "map";
    case Type::kGridMap: return "map of lists";
    case Type::kCases: return "list \\| map of lists";
    case Type::kValueList: return "list";
  }
  return "?";
}

std::string cell(const std::string& s) {
  std::string o;
  for (const char c : s) o += c == '|' ? std::string("\\|") : std::string(1, c);
  return o;
}

const char* kIntro =
    "# Study files (`cefc study`)\n\n"
    "<!-- Generated from tools/study_schema.cpp by study_schema::study_reference_md(); do not edit.\n"
    "     Regenerate: CEFC_REGENERATE_DOCS=1 ctest --test-dir build -R Study.Docs -->\n\n"
    "A study is a grid of scenarios run in process (or, with `--distributed`, as `cefc run`\n"
    "children), one row per run in `runs.csv`:\n\n"
    "    cefc study studies/delay_sweep.yaml --out results/delay_sweep [--jobs N]\n"
    "              [--figure-format png,svg,pdf] [--no-figures] [--check]\n\n"
    "```yaml\n"
    "title: Formation time against the one-way delay\n"
    "base: ../scenarios/paper.yaml      # relative to this file\n"
    "set: {time.duration: 60}           # every run\n"
    "cases:                             # one line (or panel) per case\n"
    "  - {name: baseline, set: {law.name: baseline}}\n"
    "  - {name: coupled-q5, set: {law.name: coupled, law.q: 5}}\n"
    "grid:\n"
    "  netem.delay: [\"\", \"delay 20ms\", \"delay 50ms\", \"delay 100ms\"]   # the axis\n"
    "  seed: [1, 2, 3]                                              # repeats\n"
    "```\n\n"
    "Examples: [`studies/delay_sweep.yaml`](../../studies/delay_sweep.yaml) (one axis),\n"
    "[`studies/assumption1.yaml`](../../studies/assumption1.yaml) (864 runs),\n"
    "[`studies/stability.yaml`](../../studies/stability.yaml) (180 runs),\n"
    "[`studies/delay.yaml`](../../studies/delay.yaml); how to run one and read it:\n"
    "[experiments](../how-to/experiments.md).\n\n";

const char* kShapes =
    "## Mistakes\n\n"
    "Every mistake in the file is reported at once, one line each, naming the file, the line,\n"
    "the case, the key, the value and what is allowed, e.g.\n"
    "`studies/s.yaml:9: cases.law[1] (coupled-q5): set law.q = -1: must be a finite number > 0`.\n"
    "Each value of `set`, of a case's `set` and of the grid is tried on the base scenario\n"
    "when the file is loaded; then every run's scenario is loaded and checked before the first\n"
    "run starts (`--check` stops there). A case name or grid value given twice, a dimension\n"
    "named like a runs.csv column and more than 100000 runs are refused. A `chain.*` override\n"
    "makes the base drop its robots and formation (the chain generator replaces both).\n\n"
    "## What a study writes\n\n"
    "- `runs.csv`: one row per run, appended as runs finish; a second invocation with the same\n"
    "  `--out` skips the runs already there (resume). Columns: `run_key` (the case names and\n"
    "  swept values: `case=baseline;netem.delay=delay 20ms;seed=1`), one column per case\n"
    "  dimension and grid key, then the metrics below.\n"
    "- `study.json`: the study's shape for the plotting script: series, groups, axes (values\n"
    "  in the file's order, their numbers and unit where every value has one), repeats.\n"
    "- `report.md`, always (also with `--no-figures`), written by cefc itself. By the number\n"
    "  of axes (grid keys with more than one value, `seed` aside):\n"
    "  - none: one table, a row per series (mean, min and max over the repeats);\n"
    "  - one: a table per metric, a row per axis value and a column per series;\n"
    "  - two: per series and metric a table with the second axis down and the first across;\n"
    "  - more: one table per series, a row per combination of the axes' values.\n"
    "  Then, per series, where the formation time first doubled or a run first did not\n"
    "  converge along each axis (the other axes at their first value).\n"
    "- `figures/` (tools/plot_study.py; `--figure-format` picks png, svg, pdf, default png),\n"
    "  for the formation time, the leader IAE and the fraction of runs converged: one axis, a\n"
    "  line per series over the swept value, the mean over the repeats with a min-max band;\n"
    "  two axes, heatmaps (a panel per series, values to two decimals, 150 dpi); more axes,\n"
    "  one figure per pair of axes with a row of panels for each value of the other axes; no\n"
    "  axis, bars per series.\n"
    "- `shard.json`, with `--shard K/N` only: the study's fingerprint and file, the slice and\n"
    "  its runs; `cefc study merge` makes the whole study of the N shard directories\n"
    "  ([studies on a cluster](../how-to/studies-on-a-cluster.md)).\n\n"
    "Runs are numbered 0.. in the order above (cases outermost, the grid's last key\n"
    "fastest); the order depends only on the study file, so run i is the same run everywhere\n"
    "(`--shard K/N` runs the runs i with i mod N = K - 1).\n\n";

}  // namespace

std::string study_reference_md() {
  std::ostringstream md;
  md << kIntro << "## Keys\n\n| key | type | required | allowed | description |\n|---|---|---|---|---|\n";
  for (const auto& k : keys()) {
    md << "| `" << k.key << "` | " << type_name(k.type) << " | " << (k.required ? "yes" : "") << " | "
       << cell(k.allowed) << " | " << cell(k.description) << " |\n";
  }
  md << "\n" << kShapes << "## runs.csv metric columns\n\n| column | meaning |\n|---|---|\n";
  for (const auto& c : metric_columns()) md << "| `" << c.name << "` | " << cell(c.description) << " |\n";
  md << "\nFor `--distributed` runs, `hold_steps`/`tail_steps` are the agents' hold and tail\n"
        "periods, and `samples_*` the summary's network counters over every link.\n";
  return md.str();
}

}  // namespace cefc::tools::study_schema
