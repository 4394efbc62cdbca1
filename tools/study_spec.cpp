// Study files: parsing and checking (load_study, load_study_string, check_runs) and the
// grid's expansion into runs (expand, swept_columns). Contract in tools/study.hpp; the
// keys in tools/study_schema.hpp. Every mistake is collected, then thrown at once as
// runtime::InputErrors, one line each: "FILE:LINE: KEY = VALUE: what is wrong".
#include "tools/study.hpp"

#include "runtime/files.hpp"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "io/scenario_io.hpp"
#include "runtime/input_errors.hpp"
#include "sim/netem_network.hpp"
#include "tools/study_schema.hpp"

namespace cefc::tools {

namespace fs = std::filesystem;
namespace schema = study_schema;

namespace {

constexpr std::size_t kMaxIssues = 30;

// A value as --set takes it (YAML text): quoted strings stay quoted, so "" and "1" keep
// their type; sequences and maps in flow style.
std::string yaml_text(const YAML::Node& n) {
  if (n.IsScalar() && (n.Tag() == "!" || n.Scalar().empty())) {
    YAML::Emitter e;
    e << YAML::DoubleQuoted << n.Scalar();
    return e.c_str();
  }
  if (n.IsNull()) return "null";
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}
std::string label_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}
// A value for a message: one line, at most 60 characters.
std::string shown(const YAML::Node& n) {
  std::string s = n.IsNull() ? "(nothing)" : yaml_text(n);
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}
int line_of(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

fs::path resolve(const std::string& p, const fs::path& dir) {
  const fs::path path(p);
  if (path.is_absolute()) return path;
  if (fs::exists(dir / path)) return dir / path;
  return path;  // relative to the current directory (the repository root)
}

bool is_chain_key(const std::string& k) { return k == "chain" || k.rfind("chain.", 0) == 0; }
bool is_netem_key(const std::string& k) { return k.rfind("netem.", 0) == 0; }

// Reads the file's structure against the key table; collects every mistake.
class Reader {
 public:
  Reader(std::string source, fs::path dir) : source_(std::move(source)), dir_(std::move(dir)) {}

  void issue(int line, const std::string& text) {
    std::string s = source_;
    if (line > 0) s += ':' + std::to_string(line);
    issues_.emplace_back(line, s + ": " + text);
  }
  void issue(const YAML::Node& at, const std::string& text) { issue(line_of(at), text); }
  /// Every mistake, in line order.
  std::vector<std::string> issues() const {
    auto sorted = issues_;
    std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<std::string> out;
    for (auto& [line, text] : sorted) out.push_back(std::move(text));
    return out;
  }
  bool ok() const { return issues_.empty(); }

  StudySpec read(const YAML::Node& root);

 private:
  void unknown_keys(const YAML::Node& map, std::string_view parent, const std::string& where);
  std::optional<std::string> text(const YAML::Node& n, const std::string& key);
  std::optional<fs::path> base_file(const YAML::Node& n, const std::string& key);
  std::vector<StudySet> sets(const YAML::Node& n, const std::string& key);
  void grid(const YAML::Node& n, StudySpec& s);
  void cases(const YAML::Node& n, StudySpec& s);
  StudyDimension dimension(const std::string& name, const YAML::Node& list, const std::string& key);
  void unique_names(const StudySpec& s, const YAML::Node& root);

  std::string source_;
  fs::path dir_;
  std::vector<std::pair<int, std::string>> issues_;
};

void Reader::unknown_keys(const YAML::Node& map, std::string_view parent, const std::string& where) {
  const auto allowed = schema::children(parent);
  for (const auto& kv : map) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : shown(kv.first);
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      issue(kv.first, where + (where.empty() ? "" : ".") + k + ": unknown key (allowed: " +
                          schema::allowed_children(parent) + ")");
    }
  }
}

std::optional<std::string> Reader::text(const YAML::Node& n, const std::string& key) {
  if (n.IsScalar() && !n.Scalar().empty()) return n.Scalar();
  const schema::Key* k = schema::find(key);
  issue(n, key + " = " + shown(n) + ": expected " + (k ? k->allowed : "text"));
  return std::nullopt;
}

std::optional<fs::path> Reader::base_file(const YAML::Node& n, const std::string& key) {
  const auto t = text(n, key);
  if (!t) return std::nullopt;
  const fs::path p = resolve(*t, dir_);
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    issue(n, key + " = " + shown(n) + ": no such scenario file (looked in " + dir_.string() +
                 " and the current directory)");
    return std::nullopt;
  }
  return p;
}

std::vector<StudySet> Reader::sets(const YAML::Node& n, const std::string& key) {
  std::vector<StudySet> out;
  if (!n.IsMap()) {
    issue(n, key + " = " + shown(n) + ": expected a map {scenario.key: value, ...}");
    return out;
  }
  for (const auto& kv : n) out.push_back({kv.first.Scalar(), yaml_text(kv.second), line_of(kv.first)});
  return out;
}

void Reader::grid(const YAML::Node& g, StudySpec& s) {
  if (!g.IsMap()) {
    issue(g, "grid = " + shown(g) + ": expected " + schema::find("grid")->allowed);
    return;
  }
  for (const auto& kv : g) {
    StudyAxis a;
    a.key = kv.first.Scalar();
    a.line = line_of(kv.first);
    const std::string key = "grid." + a.key;
    const bool netem = is_netem_key(a.key);
    const schema::Key* rule = schema::find(netem ? "grid.netem.<name>" : "grid.<key>");
    if (!kv.second.IsSequence() || kv.second.size() == 0) {
      std::string allowed = rule->allowed;
      if (const auto at = allowed.find("<key>"); at != std::string::npos) allowed.replace(at, 5, a.key);
      issue(kv.first, key + " = " + shown(kv.second) + ": expected " + allowed);
      continue;
    }
    std::set<std::string> seen;
    for (const auto& v : kv.second) {
      if (netem && !v.IsScalar()) {
        issue(v, key + " = " + shown(v) + ": expected " + rule->allowed);
        continue;
      }
      if (!seen.insert(label_text(v)).second) {
        issue(v, key + " = " + shown(v) + ": the value is given twice (values make the run keys)");
        continue;
      }
      a.values.push_back(yaml_text(v));
      a.labels.push_back(label_text(v));
      a.lines.push_back(line_of(v));
    }
    s.grid.push_back(std::move(a));
  }
}

StudyDimension Reader::dimension(const std::string& name, const YAML::Node& list, const std::string& key) {
  StudyDimension d{name, {}};
  std::set<std::string> names;
  for (size_t j = 0; j < list.size(); ++j) {
    const YAML::Node c = list[j];
    const std::string ck = key + "[" + std::to_string(j) + "]";
    if (!c.IsMap()) {
      issue(c, ck + " = " + shown(c) + ": expected a case " + schema::find("cases[]")->allowed);
      continue;
    }
    StudyCase sc;
    sc.line = line_of(c);
    const std::string where = c["name"] && c["name"].IsScalar() ? ck + " (" + c["name"].Scalar() + ")" : ck;
    unknown_keys(c, "cases[]", where);
    if (!c["name"]) {
      issue(c, where + ".name: required (" + std::string(schema::find("cases[].name")->allowed) + ")");
      continue;
    }
    const auto nm = text(c["name"], where + ".name");
    if (!nm) continue;
    sc.name = *nm;
    if (!names.insert(sc.name).second) {
      issue(c["name"], where + ".name = " + sc.name + ": given twice in " + key + " (names make the run keys)");
    }
    if (c["base"]) sc.base = base_file(c["base"], where + ".base");
    if (c["set"]) sc.sets = sets(c["set"], where + ".set");
    d.cases.push_back(std::move(sc));
  }
  return d;
}

void Reader::cases(const YAML::Node& c, StudySpec& s) {
  if (c.IsSequence() && c.size() > 0) {
    s.dimensions.push_back(dimension("case", c, "cases"));
  } else if (c.IsMap()) {
    for (const auto& kv : c) {
      const std::string key = "cases." + kv.first.Scalar();
      if (!kv.second.IsSequence() || kv.second.size() == 0) {
        issue(kv.first, key + " = " + shown(kv.second) + ": expected a non-empty list of cases {name, set, base}");
        continue;
      }
      s.dimensions.push_back(dimension(kv.first.Scalar(), kv.second, key));
    }
  } else {
    issue(c, "cases = " + shown(c) + ": expected " + schema::find("cases")->allowed);
  }
}

void Reader::unique_names(const StudySpec& s, const YAML::Node& root) {
  std::set<std::string> names;
  for (const auto& c : swept_columns(s)) {
    if (!names.insert(c).second) issue(root, "\"" + c + "\" is swept twice (a case dimension and a grid key)");
  }
  for (const auto& c : names) {
    const auto& m = schema::metric_columns();
    if (c == "run_key" || std::any_of(m.begin(), m.end(), [&](const auto& col) { return c == col.name; })) {
      issue(root, "cases." + c + ": \"" + c + "\" names a runs.csv metric column; give the dimension another name");
    }
  }
}

StudySpec Reader::read(const YAML::Node& root) {
  StudySpec s;
  s.source = source_;
  unknown_keys(root, "", "");
  if (!root["base"]) {
    issue(root, "base: required (" + std::string(schema::find("base")->allowed) + ", e.g. ../scenarios/paper.yaml)");
  } else if (const auto b = base_file(root["base"], "base")) {
    s.base = *b;
  }
  if (root["title"]) s.title = text(root["title"], "title").value_or("");
  if (root["set"]) s.sets = sets(root["set"], "set");
  if (root["grid"]) grid(root["grid"], s);
  if (root["cases"]) cases(root["cases"], s);
  unique_names(s, root);
  return s;
}

std::string read_text(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return {};  // named by the checks that follow
  return runtime::read_input_file(p, "base scenario file");  // refused above kMaxInputFileBytes
}

// The scenario loader's message without its "--set K=V: " or "SOURCE: " prefix ("law.q
// = -1 (must be a finite number > 0)"), and the override it names (else `fallback`).
std::pair<std::string, const StudySet*> loader_reason(const std::string& what, const std::vector<StudySet>& sets,
                                                      const StudySet& fallback, const std::string& source) {
  for (auto it = sets.rbegin(); it != sets.rend(); ++it) {
    const std::string prefix = "--set " + it->key + "=" + it->value + ": ";
    if (what.rfind(prefix, 0) == 0) {
      std::string r = what.substr(prefix.size());
      if (r.rfind(it->key, 0) != 0) r = it->key + " = " + it->value + ": " + r;
      return {r, &*it};
    }
  }
  std::string r = what.rfind(source + ": ", 0) == 0 ? what.substr(source.size() + 2) : what;
  if (r.rfind(fallback.key, 0) != 0) r = fallback.key + " = " + fallback.value + ": " + r;
  return {r, &fallback};
}

// Tries each override in turn on top of the ones before it (a failing one is dropped,
// so the ones after it are tried too); every failure is an issue at its line. Returns
// `before` with the overrides that passed.
std::vector<StudySet> try_sets(const StudySpec& spec, const fs::path& base, std::vector<StudySet> before,
              const std::vector<StudySet>& sets, const std::string& where, Reader& out) {
  for (const StudySet& s : sets) {
    StudyRun run;
    run.base = base;
    run.key = where.empty() ? "set" : where;
    auto all = before;
    all.push_back(s);
    for (const auto& b : all) {
      run.sets.push_back(b.key + "=" + b.value);
      run.chain = run.chain || is_chain_key(b.key);
    }
    try {
      (void)sim::make_sample_network(run_scenario(spec, run));
      before.push_back(s);
    } catch (const std::exception& e) {
      const auto [reason, culprit] = loader_reason(e.what(), all, s, base.string() + " [" + run.key + "]");
      out.issue(culprit->line, (where.empty() ? "set " : where + ": set ") + reason);
    }
  }
  return before;
}

// Each value of the study's set, of each case and of each grid value on the base.
void check_values(StudySpec& spec, Reader& out) {
  spec.texts[spec.base] = read_text(spec.base);
  for (const auto& d : spec.dimensions) {
    for (const auto& c : d.cases) {
      if (c.base) spec.texts[*c.base] = read_text(*c.base);
    }
  }
  const std::vector<StudySet> good = try_sets(spec, spec.base, {}, spec.sets, "", out);
  for (size_t di = 0; di < spec.dimensions.size(); ++di) {
    const auto& d = spec.dimensions[di];
    for (size_t j = 0; j < d.cases.size(); ++j) {
      const StudyCase& c = d.cases[j];
      const std::string where = (spec.dimensions.size() == 1 && d.name == "case" ? std::string("cases")
                                                                                    : "cases." + d.name) +
                                "[" + std::to_string(j) + "] (" + c.name + ")";
      (void)try_sets(spec, c.base.value_or(spec.base), good, c.sets, where, out);
    }
  }
  for (const auto& a : spec.grid) {
    for (size_t v = 0; v < a.values.size(); ++v) {
      StudySet s{a.key, a.values[v], a.lines[v]};
      if (is_netem_key(a.key)) {
        if (a.labels[v].empty()) continue;
        YAML::Emitter e;
        e << YAML::DoubleQuoted << a.labels[v];
        s = {"network.default", e.c_str(), a.lines[v]};
      }
      (void)try_sets(spec, spec.base, good, {s}, "grid." + a.key + "[" + std::to_string(v) + "]", out);
    }
  }
}

[[noreturn]] void throw_issues(std::vector<std::string> issues) {
  if (issues.size() > kMaxIssues) {
    const size_t more = issues.size() - kMaxIssues;
    issues.resize(kMaxIssues);
    issues.push_back("... and " + std::to_string(more) + " more mistakes");
  }
  throw runtime::InputErrors(std::move(issues));
}

}  // namespace

StudySpec load_study_string(const std::string& text, const fs::path& dir, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw runtime::InputErrors({source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg});
  }
  if (!root.IsMap()) {
    throw runtime::InputErrors({source + ": expected a map with the keys " + schema::allowed_children("") +
                                " (docs/reference/study.md)"});
  }
  Reader reader(source, dir);
  StudySpec s = reader.read(root);
  s.title = s.title.empty() ? fs::path(source).stem().string() : s.title;
  if (!s.base.empty()) check_values(s, reader);  // what was read, even beside mistakes
  if (!reader.ok()) throw_issues(reader.issues());
  return s;
}

StudySpec load_study(const fs::path& file) {
  // Refused before parsing when larger than runtime::kMaxInputFileBytes.
  return load_study_string(runtime::read_input_file(file, "study file"), file.parent_path(), file.string());
}

void check_runs(const StudySpec& spec, const std::vector<StudyRun>& runs) {
  std::vector<std::string> issues;
  size_t failed = 0;
  for (const StudyRun& r : runs) {
    try {
      (void)sim::make_sample_network(run_scenario(spec, r));
    } catch (const std::exception& e) {
      if (++failed <= 10) issues.push_back(spec.source + ": run " + std::to_string(r.index) + ": " + e.what());
    }
  }
  if (failed > 10) issues.push_back("... " + std::to_string(failed) + " of " + std::to_string(runs.size()) + " runs fail");
  if (!issues.empty()) throw runtime::InputErrors(std::move(issues));
}

std::vector<std::string> swept_columns(const StudySpec& spec) {
  std::vector<std::string> c;
  for (const auto& d : spec.dimensions) c.push_back(d.name);
  for (const auto& a : spec.grid) c.push_back(a.key);
  return c;
}

namespace {

// The run at mixed-radix digits `idx` (the dimensions' cases, then the grid's values).
StudyRun make_run(const StudySpec& spec, const std::vector<size_t>& idx, const std::vector<std::string>& cols) {
  StudyRun r;
  r.base = spec.base;
  std::vector<StudySet> sets = spec.sets;
  for (size_t d = 0; d < spec.dimensions.size(); ++d) {
    const StudyCase& c = spec.dimensions[d].cases[idx[d]];
    if (c.base) r.base = *c.base;
    sets.insert(sets.end(), c.sets.begin(), c.sets.end());
    r.columns.push_back(c.name);
  }
  std::string fragments;
  for (size_t g = 0; g < spec.grid.size(); ++g) {
    const StudyAxis& a = spec.grid[g];
    const size_t v = idx[spec.dimensions.size() + g];
    r.columns.push_back(a.labels[v]);
    if (!is_netem_key(a.key)) {
      sets.push_back({a.key, a.values[v], a.lines[v]});
    } else if (!a.labels[v].empty()) {
      fragments += (fragments.empty() ? "" : " ") + a.labels[v];
    }
  }
  if (!fragments.empty()) {
    // appended to the network.default in force (the last one set, if any)
    std::string def;
    for (const auto& s : sets) {
      if (s.key == "network.default") def = YAML::Load(s.value).as<std::string>("");
    }
    YAML::Emitter e;
    e << YAML::DoubleQuoted << (def.empty() ? fragments : def + " " + fragments);
    sets.push_back({"network.default", e.c_str(), 0});
  }
  for (const auto& s : sets) {
    r.sets.push_back(s.key + "=" + s.value);
    r.chain = r.chain || is_chain_key(s.key);
  }
  for (size_t j = 0; j < cols.size(); ++j) r.key += (j ? ";" : "") + cols[j] + "=" + r.columns[j];
  return r;
}

}  // namespace

std::vector<StudyRun> expand(const StudySpec& spec) {
  // Mixed-radix counter over the dimensions, then the grid (last fastest).
  std::vector<size_t> radix;
  for (const auto& d : spec.dimensions) radix.push_back(d.cases.size());
  for (const auto& a : spec.grid) radix.push_back(a.values.size());
  size_t total = 1;
  for (size_t r : radix) {
    if (r > 0 && total > kMaxStudyRuns / r) total = kMaxStudyRuns + 1;  // no overflow
    else total *= r;
  }
  if (total > kMaxStudyRuns) {
    throw std::invalid_argument(spec.source + ": the grid and cases make more than " + std::to_string(kMaxStudyRuns) +
                                " runs (the product of the list lengths; allowed up to " +
                                std::to_string(kMaxStudyRuns) + "): split the study");
  }
  const auto cols = swept_columns(spec);
  std::vector<StudyRun> runs;
  runs.reserve(total);
  std::vector<size_t> idx(radix.size(), 0);
  for (size_t run = 0; run < total; ++run) {
    runs.push_back(make_run(spec, idx, cols));
    runs.back().index = run;
    for (size_t d = radix.size(); d-- > 0;) {
      if (++idx[d] < radix[d]) break;
      idx[d] = 0;
    }
  }
  return runs;
}

}  // namespace cefc::tools
