// The study runner (tools/study.hpp): the grid expands to the cross product with unique
// keys, netem fragments join into network.default, chain.* works on a robots base, a
// second invocation skips every run already in runs.csv, every mistake of a file is
// reported at once with its line, report.md is written for every shape, and
// docs/reference/study.md is the one generated from the key table.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>

#include "runtime/input_errors.hpp"
#include "tools/study.hpp"
#include "tools/study_schema.hpp"
#include "tools/study_shard.hpp"

namespace cefc::tools {
namespace {

namespace fs = std::filesystem;

const char* kStudy = R"(
base: )" CEFC_SCENARIO_DIR R"(/paper.yaml
set: {time.duration: 2, fallback.silent_after: 100}
cases:
  - {name: b, set: {law.name: baseline}}
  - {name: c, set: {law.name: coupled, law.q: 1}}
grid:
  netem.delay: ["", "delay 50ms"]
  netem.loss: ["", "loss 10%"]
  chain.n: [2, 3]
  seed: [1, 2]
)";

TEST(Study, GridIsTheCrossProductWithUniqueKeys) {
  const StudySpec spec = load_study_string(kStudy, ".");
  const auto runs = expand(spec);
  ASSERT_EQ(runs.size(), 2u * 2 * 2 * 2 * 2);
  std::set<std::string> keys;
  for (const auto& r : runs) keys.insert(r.key);
  EXPECT_EQ(keys.size(), runs.size());
  // last grid key fastest; fragments joined in grid order
  EXPECT_EQ(runs[0].key, "case=b;netem.delay=;netem.loss=;chain.n=2;seed=1");
  const StudyRun& r = runs[2 * 2 * 2 + 2 * 2];  // delay 50ms, loss 10%, n 2, seed 1
  EXPECT_EQ(r.index, 12u);
  const core::Scenario sc = run_scenario(spec, r);
  EXPECT_EQ(sc.network.default_spec, "delay 50ms loss 10%");
  EXPECT_EQ(sc.law.kind, core::LawKind::kBaseline);
  EXPECT_EQ(sc.n(), 2);
  EXPECT_EQ(run_scenario(spec, runs[2]).n(), 3);  // chain.n replaces the base's robots
  EXPECT_EQ(sc.fallback.silent_after, 100);
}

// --shard K/N: the run of index i is in slice i mod N + 1, so every run is in exactly
// one slice; 32 runs in 3 slices: 11, 11 and 10 (indices 0, 3, ..., 30 / 1, ..., 31 / 2, ..., 29).
TEST(Study, ShardKOfNHoldsTheIndicesIModNEqualKMinus1) {
  const StudyShard s = parse_shard("2/3");
  EXPECT_TRUE(s.given);
  EXPECT_FALSE(s.whole());
  EXPECT_EQ(s.k, 2u);
  EXPECT_EQ(s.n, 3u);
  const auto runs = expand(load_study_string(kStudy, "."));
  std::vector<size_t> count(3, 0);
  std::vector<size_t> second;
  for (const auto& r : runs) {
    size_t in = 0;
    for (size_t k = 1; k <= 3; ++k) {
      const StudyShard sk = parse_shard(std::to_string(k) + "/3");
      if (sk.holds(r.index)) ++in, ++count[k - 1];
    }
    EXPECT_EQ(in, 1u) << r.key;
    if (s.holds(r.index)) second.push_back(r.index);
  }
  EXPECT_EQ(count, (std::vector<size_t>{11, 11, 10}));
  ASSERT_EQ(second.size(), 11u);
  EXPECT_EQ(second.front(), 1u);
  EXPECT_EQ(second[1], 4u);
  EXPECT_EQ(second.back(), 31u);
  EXPECT_TRUE(StudyShard{}.whole());                   // no --shard: every run
  EXPECT_TRUE(parse_shard("1/1").given);               // 1/1 is a shard (its shard.json)
  for (const char* bad : {"0/3", "4/3", "3", "/3", "1/", "a/3", "1/3x", "-1/3", "1/0", " 1/3", "1/100001"}) {
    EXPECT_THROW((void)parse_shard(bad), std::invalid_argument) << bad;
  }
}

// The fingerprint names a study by its runs and bases, not by where its file is.
TEST(Study, FingerprintIsTheStudysNotItsFolders) {
  const StudySpec a = load_study_string(kStudy, ".");
  const StudySpec b = load_study_string(kStudy, "/tmp", "elsewhere.yaml");
  EXPECT_EQ(study_fingerprint(a, expand(a)), study_fingerprint(b, expand(b)));
  EXPECT_EQ(study_fingerprint(a, expand(a)).size(), 16u);
  std::string other = kStudy;
  other.replace(other.find("seed: [1, 2]"), 12, "seed: [1, 3]");
  const StudySpec c = load_study_string(other, ".");
  EXPECT_NE(study_fingerprint(a, expand(a)), study_fingerprint(c, expand(c)));
  StudySpec d = a;  // the same study on a changed base file
  d.texts.begin()->second += "\n# changed\n";
  EXPECT_NE(study_fingerprint(a, expand(a)), study_fingerprint(d, expand(d)));
}

TEST(Study, RejectsBadStudies) {
  EXPECT_THROW((void)load_study_string("grid: {law.q: [1]}", "."), std::invalid_argument);  // no base
  EXPECT_THROW((void)load_study_string("base: x.yaml\ngrid: {law.q: []}", "."), std::invalid_argument);
  EXPECT_THROW((void)load_study_string("base: x.yaml\ncases: {law_label: [{name: a}]}", "."),
               std::invalid_argument);
}

TEST(Study, CsvSplitReadsWhatCsvRowWrites) {
  StudyRun run;
  run.key = "a=\"x, y\";b=1";
  run.columns = {"x, y", "1"};
  RunOutcome o;
  o.law = "coupled q=5";
  o.network = "delay 50ms";
  const auto f = csv_split(csv_row(run, o));
  ASSERT_GE(f.size(), 5u);
  EXPECT_EQ(f[0], run.key);
  EXPECT_EQ(f[1], "x, y");
  EXPECT_EQ(f[3], "coupled q=5");
}

TEST(Study, ResumeSkipsFinishedRuns) {
  const fs::path dir = fs::temp_directory_path() / "cefc_study_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir / "s.yaml") << kStudy; }
  StudyOptions o{dir / "s.yaml", dir / "out", 2, false, false, {}};
  const StudySummary a = run_study(o);
  EXPECT_EQ(a.ran, 32u);
  EXPECT_EQ(a.failed, 0u);
  // Remove the last 5 rows, as if interrupted: exactly those run again.
  std::ifstream in(dir / "out" / "runs.csv");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  ASSERT_EQ(lines.size(), 33u);
  {
    std::ofstream out(dir / "out" / "runs.csv");
    for (size_t j = 0; j + 5 < lines.size(); ++j) out << lines[j] << "\n";
  }
  const StudySummary b = run_study(o);
  EXPECT_EQ(b.skipped, 27u);
  EXPECT_EQ(b.ran, 5u);
  fs::remove_all(dir);
}

// Every mistake at once, each naming the file, the line, the case, the key, the value
// and what is allowed.
TEST(Study, ReportsEveryMistakeAtOnceWithItsLine) {
  const std::string text = std::string("base: ") + CEFC_SCENARIO_DIR + R"(/paper.yaml
titel: x
set: {law.q: -1, time.duration: 2}
cases:
  law:
    - {name: a, set: {law.name: coupled}}
    - {name: b, set: {law.kd: -2, law.name: adaptive}}
    - {name: a, sett: {law.q: 1}}
grid:
  law.k: [1, 1]
  netem.delay: ["delay 20ms", "delay banana"]
  seed: []
)";
  try {
    (void)load_study_string(text, ".", "s.yaml");
    FAIL() << "no error";
  } catch (const runtime::InputErrors& e) {
    const auto& l = e.lines();
    std::string all;
    for (const auto& x : l) all += x + "\n";
    const auto has = [&all](const std::string& part) { return all.find(part) != std::string::npos; };
    EXPECT_TRUE(has("s.yaml:2: titel: unknown key (allowed: title, base, set, grid, cases)")) << all;
    EXPECT_TRUE(has("s.yaml:3: set law.q = -1 (")) << all;
    EXPECT_TRUE(has("s.yaml:7: cases.law[1] (b): set law.kd = -2 (")) << all;
    EXPECT_TRUE(has("s.yaml:8: cases.law[2] (a).sett: unknown key (allowed: name, set, base)")) << all;
    EXPECT_TRUE(has("s.yaml:8: cases.law[2] (a).name = a: given twice in cases.law")) << all;
    EXPECT_TRUE(has("s.yaml:10: grid.law.k = 1: the value is given twice")) << all;
    EXPECT_TRUE(has("s.yaml:11: grid.netem.delay[1]: set network.default = \"delay banana\"")) << all;
    EXPECT_TRUE(has("s.yaml:12: grid.seed = []: expected a non-empty list")) << all;
    EXPECT_EQ(l.size(), 8u) << all;
  }
}

TEST(Study, DocsAreCurrent) {
  const std::string md = study_schema::study_reference_md();
  const fs::path file = fs::path(CEFC_SOURCE_DIR) / "docs" / "reference" / "study.md";
  if (const char* r = std::getenv("CEFC_REGENERATE_DOCS"); r && std::string(r) == "1") {
    std::ofstream(file) << md;
  }
  std::ifstream in(file);
  const std::string committed((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(committed, md) << "docs/reference/study.md differs from the table: CEFC_REGENERATE_DOCS=1 ctest --test-dir build "
                              "-R Study.Docs";
  for (const auto& k : study_schema::keys()) EXPECT_NE(md.find(std::string("`") + k.key + "`"), std::string::npos);
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// A fresh temporary directory holding `yaml` as s.yaml.
fs::path study_dir(const std::string& name, const std::string& yaml) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "s.yaml") << yaml;
  return dir;
}

// A one-axis study (a delay sweep, two laws, two seeds): study.json has the axis in ms,
// report.md a row per delay with a column per law, and the degradation table.
TEST(Study, OneAxisReport) {
  const fs::path dir = study_dir("cefc_study_one_axis",
                                 "title: delay sweep\nbase: " CEFC_SCENARIO_DIR "/paper.yaml\n"
                                 "set: {time.duration: 30}\ncases:\n"
                                 "  - {name: baseline, set: {law.name: baseline}}\n"
                                 "  - {name: coupled-q5, set: {law.name: coupled, law.q: 5}}\n"
                                 "grid:\n  netem.delay: [\"\", \"delay 100ms\", \"delay 1s\"]\n  seed: [1, 2]\n");
  const StudySummary sum = run_study(StudyOptions{dir / "s.yaml", dir / "out", 2, false, false, {}});
  ASSERT_EQ(sum.ran, 12u);
  const StudySpec spec = load_study(dir / "s.yaml");
  const StudyShape shape = study_shape(spec);
  EXPECT_EQ(shape.series, "case");
  ASSERT_EQ(shape.axes.size(), 1u);
  EXPECT_EQ(shape.axes[0].numbers, (std::vector<double>{0, 100, 1000}));
  EXPECT_EQ(shape.axes[0].unit, "ms");
  EXPECT_EQ(shape.repeats, std::vector<std::string>{"seed"});
  write_study_report(dir / "out", spec);
  const std::string md = read_all(dir / "out" / "report.md");
  EXPECT_NE(md.find("# delay sweep"), std::string::npos) << md;
  EXPECT_NE(md.find("| netem.delay | baseline | coupled-q5 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| delay 100ms |"), std::string::npos) << md;
  EXPECT_NE(md.find("Where it degrades"), std::string::npos) << md;
  EXPECT_NE(md.find("12 runs from `runs.csv`"), std::string::npos) << md;
  EXPECT_NE(read_all(dir / "out" / "study.json").find("\"numbers\""), std::string::npos);
  fs::remove_all(dir);
}

// The report's formation time over two seeds is their mean with the min-max range,
// checked against runs.csv by hand (two runs that differ only by the seed under loss).
TEST(Study, ReportCellsAreMeanMinMaxOverSeeds) {
  const fs::path dir = study_dir("cefc_study_cells", "base: " CEFC_SCENARIO_DIR "/paper.yaml\n"
                                                     "set: {time.duration: 30, network.default: \"loss 30%\"}\n"
                                                     "grid:\n  seed: [1, 2]\n");
  ASSERT_EQ(run_study(StudyOptions{dir / "s.yaml", dir / "out", 1, false, false, {}}).ran, 2u);
  std::ifstream in(dir / "out" / "runs.csv");
  std::string line;
  std::getline(in, line);
  const auto header = csv_split(line);
  const size_t ft = static_cast<size_t>(std::find(header.begin(), header.end(), "formation_time_s") - header.begin());
  std::vector<double> v;
  while (std::getline(in, line)) v.push_back(std::stod(csv_split(line)[ft]));
  ASSERT_EQ(v.size(), 2u);
  ASSERT_NE(v[0], v[1]);
  char want[96];
  std::snprintf(want, sizeof want, "| %.2f (%.2f-%.2f) |", (v[0] + v[1]) / 2, std::min(v[0], v[1]),
                std::max(v[0], v[1]));
  const fs::path report = write_study_report(dir / "out", load_study(dir / "s.yaml"));
  const std::string md = read_all(report);
  EXPECT_NE(md.find(want), std::string::npos) << want << "\n" << md;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cefc::tools
