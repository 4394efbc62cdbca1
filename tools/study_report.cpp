// A study's shape (study_shape), DIR/study.json for the plotting script and DIR/report.md
// for any number of axes (write_study_report). Contract in tools/study.hpp.
//
// Every table cell aggregates the runs of one group, one series and one value of every
// axis, over the repeats (seeds): the formation time as the mean, min and max of the runs
// that formed (and how many did, when not all), the leader IAE as mean, min and max, and
// the fraction of runs converged. Numbers to two decimals.
#include "tools/study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/scenario_schema.hpp"
#include "runtime/files.hpp"
#include "runtime/format.hpp"

namespace cefc::tools {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

// "delay 20ms" -> (20, "ms"), "loss 5%" -> (5, "%"), "" -> (0, ""); else nothing. Times
// in ms.
std::optional<std::pair<double, std::string>> fragment_number(const std::string& label) {
  if (label.empty()) return std::pair<double, std::string>{0.0, ""};
  std::istringstream in(label);
  std::string word, value, extra;
  if (!(in >> word >> value) || (in >> extra)) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end == value.c_str() || !std::isfinite(v)) return std::nullopt;
  const std::string unit = end;
  static const std::map<std::string, double> to_ms{{"s", 1e3}, {"sec", 1e3}, {"ms", 1.0}, {"msec", 1.0},
                                                   {"us", 1e-3}, {"usec", 1e-3}};
  if (const auto t = to_ms.find(unit); t != to_ms.end()) return std::pair{v * t->second, std::string("ms")};
  if (unit == "%" || unit.empty()) return std::pair{v, unit};
  return std::nullopt;
}

StudyAxisShape axis_shape(const StudyAxis& a) {
  StudyAxisShape s{a.key, a.labels, {}, ""};
  const bool netem = a.key.rfind("netem.", 0) == 0;
  std::vector<double> nums;
  std::string unit;
  for (const auto& l : a.labels) {
    std::optional<std::pair<double, std::string>> v;
    if (netem) {
      v = fragment_number(l);
    } else {
      char* end = nullptr;
      const double d = std::strtod(l.c_str(), &end);
      if (!l.empty() && *end == '\0' && std::isfinite(d)) v = std::pair{d, std::string()};
    }
    if (!v || (!v->second.empty() && !unit.empty() && v->second != unit)) return s;
    if (!v->second.empty()) unit = v->second;
    nums.push_back(v->first);
  }
  auto sorted = nums;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return s;  // two labels, one number
  s.numbers = nums;
  if (netem) {
    s.unit = unit;
  } else if (const auto* p = core::schema::find_param(a.key); p && std::string(p->unit) != "-") {
    s.unit = p->unit;
  }
  return s;
}

}  // namespace

StudyShape study_shape(const StudySpec& spec) {
  StudyShape s;
  s.series = spec.dimensions.empty() ? "law_label" : spec.dimensions.back().name;
  for (size_t d = 0; d + 1 < spec.dimensions.size(); ++d) s.groups.push_back(spec.dimensions[d].name);
  for (const auto& a : spec.grid) {
    if (a.key == "seed") {
      s.repeats.push_back(a.key);
    } else if (a.values.size() == 1) {
      s.constants.push_back(a.key);
    } else {
      s.axes.push_back(axis_shape(a));
    }
  }
  return s;
}

void write_study_json(const fs::path& dir, const StudySpec& spec) {
  const StudyShape s = study_shape(spec);
  json j;
  j["study"] = spec.source;
  j["title"] = spec.title;
  j["series"] = s.series;
  j["groups"] = s.groups;
  j["axes"] = json::array();
  for (const auto& a : s.axes) {
    j["axes"].push_back({{"key", a.key}, {"labels", a.labels},
                         {"numbers", a.numbers.empty() ? json(nullptr) : json(a.numbers)}, {"unit", a.unit}});
  }
  j["repeats"] = s.repeats;
  j["constants"] = s.constants;
  runtime::write_file_atomic(dir / "study.json", j.dump(2) + "\n");
}

namespace {

// The runs of one cell.
struct Agg {
  std::vector<double> ft, iae;  // ft: the runs that formed
  size_t runs = 0, converged = 0;
};

std::string fx(double v) { return runtime::format_fixed(v, 2); }
std::string range(const std::vector<double>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  const std::string mean = fx(sum / static_cast<double>(v.size()));
  return v.size() == 1 || *lo == *hi ? mean : mean + " (" + fx(*lo) + "-" + fx(*hi) + ")";
}
std::string ft_text(const Agg& a) {
  if (a.runs == 0) return "-";
  if (a.ft.empty()) return "never";
  std::string s = range(a.ft);
  if (a.ft.size() < a.runs) s += ", " + std::to_string(a.ft.size()) + "/" + std::to_string(a.runs) + " formed";
  return s;
}
std::string iae_text(const Agg& a) { return a.iae.empty() ? "-" : range(a.iae); }
std::string conv_text(const Agg& a) {
  return a.runs == 0 ? "-" : fx(static_cast<double>(a.converged) / static_cast<double>(a.runs));
}
double ft_mean(const Agg& a) {
  if (a.ft.empty() || a.ft.size() < a.runs) return NAN;
  double s = 0;
  for (double x : a.ft) s += x;
  return s / static_cast<double>(a.ft.size());
}

struct Metric {
  const char* title;
  std::string (*text)(const Agg&);
};
const Metric kMetrics[] = {{"formation time [s]", ft_text}, {"leader IAE [m s]", iae_text},
                           {"converged (fraction of runs)", conv_text}};

// runs.csv read into cells: (group, series, axis values) -> Agg.
struct Table {
  StudyShape shape;
  std::vector<std::string> groups, series;  // in the study's order
  std::map<std::vector<std::string>, Agg> cells;
  size_t rows = 0, missing = 0;

  const Agg& at(const std::string& g, const std::string& s, const std::vector<std::string>& axes) const {
    static const Agg none;
    std::vector<std::string> k{g, s};
    k.insert(k.end(), axes.begin(), axes.end());
    const auto it = cells.find(k);
    return it == cells.end() ? none : it->second;
  }
};

std::map<std::string, std::vector<std::string>> read_runs_csv(const fs::path& file, std::vector<std::string>& header) {
  std::map<std::string, std::vector<std::string>> rows;
  std::ifstream in(file);
  std::string line;
  if (!std::getline(in, line)) return rows;
  header = csv_split(line);
  while (std::getline(in, line)) {
    auto f = csv_split(line);
    if (f.size() == header.size()) rows[f[0]] = std::move(f);
  }
  return rows;
}

Table make_table(const fs::path& dir, const StudySpec& spec) {
  Table t;
  t.shape = study_shape(spec);
  std::vector<std::string> header;
  const auto rows = read_runs_csv(dir / "runs.csv", header);
  const auto col = [&header](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const auto swept = swept_columns(spec);
  const auto pos = [&swept](const std::string& name) {
    return static_cast<size_t>(std::find(swept.begin(), swept.end(), name) - swept.begin());
  };
  const size_t ft = col("formation_time_s"), iae = col("leader_iae"), conv = col("converged");
  const size_t law = col("law_label"), series = pos(t.shape.series);
  // Without cases the series is the law, unless the law varies along the axes: then one.
  std::set<std::string> laws;
  for (const auto& [key, f] : rows) laws.insert(law < f.size() ? f[law] : "");
  const bool one_series = series >= swept.size() && laws.size() > 1;
  for (const StudyRun& r : expand(spec)) {
    const auto row = rows.find(r.key);
    if (row == rows.end() || ft >= header.size()) {
      ++t.missing;
      continue;
    }
    const auto& f = row->second;
    std::string g;
    for (const auto& name : t.shape.groups) g += (g.empty() ? "" : ", ") + r.columns[pos(name)];
    const std::string s = series < swept.size() ? r.columns[series] : one_series ? "all runs" : f[law];
    if (std::find(t.groups.begin(), t.groups.end(), g) == t.groups.end()) t.groups.push_back(g);
    if (std::find(t.series.begin(), t.series.end(), s) == t.series.end()) t.series.push_back(s);
    std::vector<std::string> k{g, s};
    for (const auto& a : t.shape.axes) k.push_back(r.columns[pos(a.key)]);
    Agg& a = t.cells[k];
    ++a.runs;
    ++t.rows;
    if (!f[ft].empty()) a.ft.push_back(std::strtod(f[ft].c_str(), nullptr));
    if (!f[iae].empty() && f[iae] != "nan") a.iae.push_back(std::strtod(f[iae].c_str(), nullptr));
    a.converged += f[conv] == "1" ? 1 : 0;
  }
  return t;
}

// Every combination of the axes' labels, the last axis fastest.
std::vector<std::vector<std::string>> combinations(const std::vector<StudyAxisShape>& axes) {
  std::vector<std::vector<std::string>> out{{}};
  for (const auto& a : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& prefix : out) {
      for (const auto& l : a.labels) {
        next.push_back(prefix);
        next.back().push_back(l);
      }
    }
    out = std::move(next);
  }
  return out;
}

std::string show(const std::string& label) { return label.empty() ? "none" : label; }

std::string row_md(const std::vector<std::string>& cells) {
  std::string s = "|";
  for (const auto& c : cells) s += " " + c + " |";
  return s + "\n";
}
std::string rule_md(size_t n) {
  std::string s = "|";
  for (size_t j = 0; j < n; ++j) s += "---|";
  return s + "\n";
}

void no_axis(std::ostream& md, const Table& t, const std::string& g) {
  md << row_md({"series", kMetrics[0].title, kMetrics[1].title, kMetrics[2].title}) << rule_md(4);
  for (const auto& s : t.series) {
    const Agg& a = t.at(g, s, {});
    md << row_md({s, ft_text(a), iae_text(a), conv_text(a)});
  }
  md << "\n";
}

void one_axis(std::ostream& md, const Table& t, const std::string& g) {
  const StudyAxisShape& x = t.shape.axes[0];
  for (const Metric& m : kMetrics) {
    md << m.title << ", a row per " << x.key << ":\n\n";
    std::vector<std::string> head{x.key};
    head.insert(head.end(), t.series.begin(), t.series.end());
    md << row_md(head) << rule_md(head.size());
    for (const auto& v : x.labels) {
      std::vector<std::string> cells{show(v)};
      for (const auto& s : t.series) cells.push_back(m.text(t.at(g, s, {v})));
      md << row_md(cells);
    }
    md << "\n";
  }
}

void two_axes(std::ostream& md, const Table& t, const std::string& g) {
  const StudyAxisShape &x = t.shape.axes[0], &y = t.shape.axes[1];
  for (const auto& s : t.series) {
    for (const Metric& m : kMetrics) {
      md << m.title << ", " << s << " (" << y.key << " down, " << x.key << " across):\n\n";
      std::vector<std::string> head{""};
      for (const auto& v : x.labels) head.push_back(show(v));
      md << row_md(head) << rule_md(head.size());
      for (const auto& w : y.labels) {
        std::vector<std::string> cells{show(w)};
        for (const auto& v : x.labels) cells.push_back(m.text(t.at(g, s, {v, w})));
        md << row_md(cells);
      }
      md << "\n";
    }
  }
}

void more_axes(std::ostream& md, const Table& t, const std::string& g) {
  constexpr size_t kMaxRows = 500;
  const auto combos = combinations(t.shape.axes);
  for (const auto& s : t.series) {
    md << s << ", a row per combination of the axes:\n\n";
    std::vector<std::string> head;
    for (const auto& a : t.shape.axes) head.push_back(a.key);
    for (const Metric& m : kMetrics) head.emplace_back(m.title);
    md << row_md(head) << rule_md(head.size());
    for (size_t j = 0; j < combos.size() && j < kMaxRows; ++j) {
      std::vector<std::string> cells;
      for (const auto& v : combos[j]) cells.push_back(show(v));
      for (const Metric& m : kMetrics) cells.push_back(m.text(t.at(g, s, combos[j])));
      md << row_md(cells);
    }
    if (combos.size() > kMaxRows) md << "\n(the first " << kMaxRows << " of " << combos.size() << "; all in runs.csv)\n";
    md << "\n";
  }
}

// Along each axis, the others at their first value: where the formation time first
// doubled (or a run did not form) and where a run first did not converge.
void degradation(std::ostream& md, const Table& t, const std::string& g) {
  if (t.shape.axes.empty()) return;
  md << "Where it degrades (the other axes at their first value; against the formation time at the first "
        "value of every axis):\n\n";
  std::vector<std::string> head{"series", "formation time at the first values [s]"};
  for (const auto& a : t.shape.axes) {
    head.push_back("2x formation time from " + a.key);
    head.push_back("not converged from " + a.key);
  }
  md << row_md(head) << rule_md(head.size());
  std::vector<std::string> first;
  for (const auto& a : t.shape.axes) first.push_back(a.labels.front());
  for (const auto& s : t.series) {
    const double ft0 = ft_mean(t.at(g, s, first));
    std::vector<std::string> cells{s, std::isnan(ft0) ? "not every run formed" : fx(ft0)};
    for (size_t ai = 0; ai < t.shape.axes.size(); ++ai) {
      std::string doubled = "none up to the grid's end", unconv = doubled;
      for (const auto& v : t.shape.axes[ai].labels) {
        auto at = first;
        at[ai] = v;
        const Agg& a = t.at(g, s, at);
        if (a.runs == 0) continue;
        const double ft = ft_mean(a);
        if (doubled.front() == 'n' && !std::isnan(ft0) && (std::isnan(ft) || ft >= 2 * ft0)) doubled = show(v);
        if (unconv.front() == 'n' && a.converged < a.runs) unconv = show(v);
      }
      cells.push_back(std::isnan(ft0) ? "-" : doubled);
      cells.push_back(unconv);
    }
    md << row_md(cells);
  }
  md << "\n";
}

void header(std::ostream& md, const Table& t, const StudySpec& spec) {
  md << "# " << spec.title << "\n\n";
  md << "Study `" << spec.source << "`: " << t.rows << " runs from `runs.csv`";
  if (t.missing) md << " (" << t.missing << " of the study's runs are not in it: failed or not run yet)";
  md << ". Series (a line or panel each): `" << t.shape.series << "`";
  if (!t.shape.groups.empty()) {
    md << "; groups:";
    for (const auto& g : t.shape.groups) md << " `" << g << "`";
  }
  md << ". Axes:";
  if (t.shape.axes.empty()) md << " none";
  for (const auto& a : t.shape.axes) {
    md << " `" << a.key << "` (";
    for (size_t j = 0; j < a.labels.size(); ++j) md << (j ? ", " : "") << show(a.labels[j]);
    md << ")";
  }
  md << ".";
  if (!t.shape.repeats.empty()) md << " Repeats: `seed` (each cell: mean, min-max over them).";
  if (!t.shape.constants.empty()) {
    md << " Constants:";
    for (const auto& c : t.shape.constants) md << " `" << c << "`";
    md << ".";
  }
  md << "\n\nFormation time: mean (min-max) over the runs whose formation completed, with how many did when "
        "not all; `never` when none did. Leader IAE: mean (min-max). Converged: the fraction of runs.\n\n";
}

void figures(std::ostream& md, const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "figures", ec)) {
    const auto ext = e.path().extension();
    if (ext == ".png" || ext == ".svg" || ext == ".pdf") files.push_back(e.path().filename());
  }
  std::sort(files.begin(), files.end());
  md << "## Figures\n\n";
  if (files.empty()) md << "No figures (see figures/plot.log, or the study ran with --no-figures).\n\n";
  std::string others;  // svg and pdf: linked
  for (const auto& f : files) {
    if (f.extension() == ".png") {
      md << "![" << f.stem().string() << "](figures/" << f.string() << ")\n\n";
    } else {
      others += (others.empty() ? "" : ", ") + ("[" + f.string() + "](figures/" + f.string() + ")");
    }
  }
  if (!others.empty()) md << "Also: " << others << "\n\n";
}

}  // namespace

fs::path write_study_report(const fs::path& dir, const StudySpec& spec) {
  const Table t = make_table(dir, spec);
  std::ostringstream md;
  header(md, t, spec);
  for (const auto& g : t.groups) {
    if (!g.empty()) md << "## " << g << "\n\n";
    switch (t.shape.axes.size()) {
      case 0: no_axis(md, t, g); break;
      case 1: one_axis(md, t, g); break;
      case 2: two_axes(md, t, g); break;
      default: more_axes(md, t, g); break;
    }
    degradation(md, t, g);
  }
  if (t.groups.empty()) md << "No run has finished yet.\n\n";
  figures(md, dir);
  const fs::path file = dir / "report.md";
  runtime::write_file_atomic(file, md.str());
  return file;
}

}  // namespace cefc::tools
