// The study runner (tools/study.hpp): the grid expands to the cross product with unique
// keys, netem fragments join into network.default, chain.* works on a robots base, and a
// second invocation skips every run already in runs.csv.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "tools/study.hpp"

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
  const auto read = [](const fs::path& p) -> const std::string& {
    static std::string text;
    std::ifstream in(p);
    text.assign(std::istreambuf_iterator<char>(in), {});
    return text;
  };
  const core::Scenario sc = run_scenario(r, read);
  EXPECT_EQ(sc.network.default_spec, "delay 50ms loss 10%");
  EXPECT_EQ(sc.law.kind, core::LawKind::kBaseline);
  EXPECT_EQ(sc.n(), 2);
  EXPECT_EQ(run_scenario(runs[2], read).n(), 3);  // chain.n replaces the base's robots
  EXPECT_EQ(sc.fallback.silent_after, 100);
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
  StudyOptions o{dir / "s.yaml", dir / "out", 2, false, false};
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

}  // namespace
}  // namespace cefc::tools
