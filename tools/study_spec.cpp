// Study files: parsing (load_study, load_study_string) and the grid's expansion into
// runs (expand, swept_columns). Contract in tools/study.hpp. Errors: std::invalid_argument
// naming the study file and the key.
#include "tools/study.hpp"

#include "core/bounds.hpp"
#include "io/law_text.hpp"
#include "runtime/format.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unistd.h>

#include <yaml-cpp/yaml.h>

#include "core/formation.hpp"
#include "core/laws.hpp"
#include "io/scenario_io.hpp"
#include "sim/netem_network.hpp"
#include "sim/simulator.hpp"
#include "runtime/progress.hpp"
#include "runtime/stop_signal.hpp"

namespace cefc::tools {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& msg) {
  throw std::invalid_argument(source + ": " + msg);
}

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

fs::path resolve(const std::string& p, const fs::path& dir) {
  const fs::path path(p);
  if (path.is_absolute()) return path;
  if (fs::exists(dir / path)) return dir / path;
  return path;  // relative to the current directory (the repository root)
}

std::vector<std::pair<std::string, std::string>> read_sets(const YAML::Node& m, const std::string& key,
                                                           const std::string& source) {
  std::vector<std::pair<std::string, std::string>> out;
  if (!m) return out;
  if (!m.IsMap()) fail(source, key + ": expected a map {key.path: value, ...}");
  for (const auto& kv : m) out.emplace_back(kv.first.Scalar(), yaml_text(kv.second));
  return out;
}

StudyCase read_case(const YAML::Node& c, const std::string& key, const fs::path& dir,
                    const std::string& source) {
  if (!c.IsMap() || !c["name"]) fail(source, key + ": expected {name, set: {...}, base: FILE}");
  StudyCase sc;
  for (const auto& kv : c) {
    const std::string k = kv.first.Scalar();
    if (k != "name" && k != "set" && k != "base") {
      fail(source, "unknown key \"" + key + "." + k + "\" (allowed: name, set, base)");
    }
  }
  sc.name = c["name"].Scalar();
  if (c["base"]) sc.base = resolve(c["base"].Scalar(), dir);
  sc.sets = read_sets(c["set"], key + ".set", source);
  return sc;
}

bool is_chain_key(const std::string& k) { return k == "chain" || k.rfind("chain.", 0) == 0; }


}  // namespace

StudySpec load_study_string(const std::string& text, const fs::path& dir, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(source, std::string("YAML: ") + e.what());
  }
  if (!root.IsMap()) fail(source, "expected a map with base, grid, cases");
  for (const auto& kv : root) {
    const std::string k = kv.first.Scalar();
    if (k != "base" && k != "grid" && k != "cases" && k != "set") {
      fail(source, "unknown key \"" + k + "\" (allowed: base, set, grid, cases)");
    }
  }
  StudySpec s;
  if (!root["base"]) fail(source, "base: required (a scenario file such as scenarios/paper.yaml)");
  s.base = resolve(root["base"].Scalar(), dir);
  s.sets = read_sets(root["set"], "set", source);
  if (const auto g = root["grid"]) {
    if (!g.IsMap()) fail(source, "grid: expected a map {key.path: [values], ...}");
    for (const auto& kv : g) {
      StudyAxis a;
      a.key = kv.first.Scalar();
      const std::string key = "grid." + a.key;
      if (!kv.second.IsSequence() || kv.second.size() == 0) fail(source, key + ": expected a non-empty list");
      for (const auto& v : kv.second) {
        a.values.push_back(yaml_text(v));
        a.labels.push_back(label_text(v));
        if (a.key.rfind("netem.", 0) == 0 && !v.IsScalar()) fail(source, key + ": netem fragments are strings");
      }
      s.grid.push_back(std::move(a));
    }
  }
  if (const auto c = root["cases"]) {
    if (c.IsSequence()) {
      StudyDimension d{"case", {}};
      for (size_t j = 0; j < c.size(); ++j) {
        d.cases.push_back(read_case(c[j], "cases[" + std::to_string(j) + "]", dir, source));
      }
      s.dimensions.push_back(std::move(d));
    } else if (c.IsMap()) {
      for (const auto& kv : c) {
        StudyDimension d{kv.first.Scalar(), {}};
        const std::string key = "cases." + d.name;
        if (!kv.second.IsSequence() || kv.second.size() == 0) fail(source, key + ": expected a non-empty list");
        for (size_t j = 0; j < kv.second.size(); ++j) {
          d.cases.push_back(read_case(kv.second[j], key + "[" + std::to_string(j) + "]", dir, source));
        }
        s.dimensions.push_back(std::move(d));
      }
    } else {
      fail(source, "cases: expected a list of {name, set} or a map of such lists");
    }
  }
  for (const auto& d : s.dimensions) {
    std::set<std::string> case_names;
    for (const auto& c : d.cases) {
      if (!case_names.insert(c.name).second) {
        fail(source, "cases." + d.name + ": the name \"" + c.name + "\" is given twice (names make the run keys)");
      }
    }
  }
  for (const auto& a : s.grid) {
    std::set<std::string> labels;
    for (const auto& l : a.labels) {
      if (!labels.insert(l).second) fail(source, "grid." + a.key + ": the value \"" + l + "\" is given twice");
    }
  }
  std::set<std::string> names;
  for (const auto& c : swept_columns(s)) {
    if (!names.insert(c).second) fail(source, "\"" + c + "\" is swept twice");
  }
  const auto header = csv_header(StudySpec{});
  for (const auto& c : names) {
    if (c == "run_key" || std::find(header.begin(), header.end(), c) != header.end()) {
      fail(source, "\"" + c + "\" names a runs.csv metric column; give the case dimension another name");
    }
  }
  return s;
}

StudySpec load_study(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot read the study file");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_study_string(ss.str(), file.parent_path(), file.string());
}

std::vector<std::string> swept_columns(const StudySpec& spec) {
  std::vector<std::string> c;
  for (const auto& d : spec.dimensions) c.push_back(d.name);
  for (const auto& a : spec.grid) c.push_back(a.key);
  return c;
}

std::vector<StudyRun> expand(const StudySpec& spec) {
  // Mixed-radix counter over the dimensions, then the grid (last fastest).
  std::vector<size_t> radix;
  for (const auto& d : spec.dimensions) radix.push_back(d.cases.size());
  for (const auto& a : spec.grid) radix.push_back(a.values.size());
  const auto cols = swept_columns(spec);
  size_t total = 1;
  for (size_t r : radix) {
    if (r > 0 && total > kMaxStudyRuns / r) total = kMaxStudyRuns + 1;  // no overflow
    else total *= r;
  }
  if (total > kMaxStudyRuns) {
    throw std::invalid_argument("study: the grid and cases make more than " + std::to_string(kMaxStudyRuns) +
                                " runs (the product of the list lengths; allowed up to " +
                                std::to_string(kMaxStudyRuns) + "): split the study");
  }
  std::vector<StudyRun> runs;
  runs.reserve(total);
  std::vector<size_t> idx(radix.size(), 0);
  for (size_t run = 0; run < total; ++run) {
    StudyRun r;
    r.base = spec.base;
    std::vector<std::pair<std::string, std::string>> sets = spec.sets;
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
      if (a.key.rfind("netem.", 0) == 0) {
        if (!a.labels[v].empty()) {
          if (!fragments.empty()) fragments += ' ';
          fragments += a.labels[v];
        }
      } else {
        sets.emplace_back(a.key, a.values[v]);
      }
    }
    if (!fragments.empty()) {
      // appended to the network.default in force (the last one set, if any)
      std::string def;
      for (const auto& [k, v] : sets) {
        if (k == "network.default") def = YAML::Load(v).as<std::string>("");
      }
      YAML::Emitter e;
      e << YAML::DoubleQuoted << (def.empty() ? fragments : def + " " + fragments);
      sets.emplace_back("network.default", e.c_str());
    }
    for (const auto& [k, v] : sets) {
      r.sets.push_back(k + "=" + v);
      r.chain = r.chain || is_chain_key(k);
    }
    for (size_t j = 0; j < cols.size(); ++j) {
      if (j) r.key += ';';
      r.key += cols[j];
      r.key += '=';
      r.key += r.columns[j];
    }
    runs.push_back(std::move(r));
    for (size_t d = radix.size(); d-- > 0;) {
      if (++idx[d] < radix[d]) break;
      idx[d] = 0;
    }
  }
  return runs;
}


}  // namespace cefc::tools
