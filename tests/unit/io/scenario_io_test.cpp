// The scenario loader: the issue's example gives the paper's defaults, every rejection
// is one line naming the key and the value, --set overrides, and the echo round-trips.
#include "io/scenario_io.hpp"
#include "core/presets.hpp"
#include "core/scenario_schema.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace cefc::io {
namespace {

using core::Scenario;

// The issue's example, verbatim (also shipped as scenarios/paper.yaml).
const char* kIssueExample = R"(robots: [[0, 0, 0], [-4, 2, 0], [-8, 2, 0]]   # initial (x, y, theta); robots[0] is the reference
formation: [{L: 1.0, psi: 1.5707963267948966}] # one link per follower, robots 2..n
reference: [{until: 20, v: [0.3, 0.0]}, {until: 40, v: [0.0, 0.3]}, {v: [0.3, 0.0]}]
law: {name: coupled, q: 5.0, k: 1.0}           # baseline {k} | coupled {q, k} | adaptive {kd, k}
reading: delayed                               # delayed | exact
limits: {v_max: 1.0}
time: {dt: 0.01, duration: 80.0}
metrics: {threshold: 0.05}
record: {every: 1}                             # trajectory row every N steps; 0 = none
)";

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Field by field, doubles bit for bit.
void expect_equal(const Scenario& a, const Scenario& b) {
  ASSERT_EQ(a.robots.size(), b.robots.size());
  for (size_t i = 0; i < a.robots.size(); ++i) {
    EXPECT_TRUE(same_bits(a.robots[i].x, b.robots[i].x)) << i;
    EXPECT_TRUE(same_bits(a.robots[i].y, b.robots[i].y)) << i;
    EXPECT_TRUE(same_bits(a.robots[i].theta, b.robots[i].theta)) << i;
  }
  ASSERT_EQ(a.formation.size(), b.formation.size());
  for (size_t j = 0; j < a.formation.size(); ++j) {
    EXPECT_TRUE(same_bits(a.formation[j].L, b.formation[j].L)) << j;
    EXPECT_TRUE(same_bits(a.formation[j].psi, b.formation[j].psi)) << j;
  }
  ASSERT_EQ(a.reference.size(), b.reference.size());
  for (size_t j = 0; j < a.reference.size(); ++j) {
    EXPECT_TRUE(same_bits(a.reference[j].until, b.reference[j].until)) << j;
    EXPECT_TRUE(same_bits(a.reference[j].v.x(), b.reference[j].v.x())) << j;
    EXPECT_TRUE(same_bits(a.reference[j].v.y(), b.reference[j].v.y())) << j;
  }
  EXPECT_EQ(a.law.kind, b.law.kind);
  EXPECT_TRUE(same_bits(a.law.q, b.law.q));
  EXPECT_TRUE(same_bits(a.law.k, b.law.k));
  EXPECT_TRUE(same_bits(a.law.kd, b.law.kd));
  EXPECT_EQ(a.reading, b.reading);
  EXPECT_TRUE(same_bits(a.limits.v_max, b.limits.v_max));
  EXPECT_EQ(a.limits.saturation, b.limits.saturation);
  EXPECT_TRUE(same_bits(a.dt, b.dt));
  EXPECT_TRUE(same_bits(a.duration, b.duration));
  EXPECT_TRUE(same_bits(a.threshold, b.threshold));
  EXPECT_EQ(a.record_every, b.record_every);
  EXPECT_EQ(a.plant, b.plant);
  EXPECT_TRUE(same_bits(a.swerve.geometry.wheelbase, b.swerve.geometry.wheelbase));
  EXPECT_TRUE(same_bits(a.swerve.geometry.track, b.swerve.geometry.track));
  EXPECT_TRUE(same_bits(a.swerve.wheel_speed_max, b.swerve.wheel_speed_max));
  EXPECT_TRUE(same_bits(a.swerve.steer_rate_max, b.swerve.steer_rate_max));
  EXPECT_TRUE(same_bits(a.swerve.k_theta, b.swerve.k_theta));
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.fallback.silent_after, b.fallback.silent_after);
  EXPECT_TRUE(same_bits(a.realtime.control_hz, b.realtime.control_hz));
  EXPECT_TRUE(same_bits(a.realtime.plant_hz, b.realtime.plant_hz));
  EXPECT_EQ(a.realtime.priority, b.realtime.priority);
  EXPECT_EQ(a.network.default_spec, b.network.default_spec);
  EXPECT_EQ(a.network.links, b.network.links);
  ASSERT_EQ(a.network.windows.size(), b.network.windows.size());
  for (size_t j = 0; j < a.network.windows.size(); ++j) {
    EXPECT_TRUE(same_bits(a.network.windows[j].from, b.network.windows[j].from));
    EXPECT_TRUE(same_bits(a.network.windows[j].to, b.network.windows[j].to));
    EXPECT_EQ(a.network.windows[j].links, b.network.windows[j].links);
    EXPECT_EQ(a.network.windows[j].spec, b.network.windows[j].spec);
  }
}

// The message of the std::invalid_argument the loader throws ("" when it accepts).
std::string error_of(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    (void)load_scenario_string(yaml, sets, "scenario.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string error_of_file(const std::string& path) {
  try {
    (void)load_scenario(path);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// One line that names the key and the value.
void expect_rejected(const std::string& yaml, const std::string& key, const std::string& value,
                     const std::vector<std::string>& sets = {}) {
  const std::string msg = error_of(yaml, sets);
  ASSERT_FALSE(msg.empty()) << "accepted: " << yaml;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_NE(msg.find(key), std::string::npos) << "key " << key << " not in: " << msg;
  EXPECT_NE(msg.find(value), std::string::npos) << "value " << value << " not in: " << msg;
}

TEST(LoadScenario, IssueExampleGivesThePaperDefaults) {
  expect_equal(load_scenario_string(kIssueExample), Scenario{});
  expect_equal(load_scenario(CEFC_SCENARIO_DIR "/paper.yaml"), Scenario{});
}

TEST(LoadScenario, EmptyDocumentIsTheDefaultScenario) {
  expect_equal(load_scenario_string(""), Scenario{});
  expect_equal(load_scenario_string("{}"), Scenario{});
}

TEST(LoadScenario, Chain6FileLoads) {
  const Scenario s = load_scenario(CEFC_SCENARIO_DIR "/chain6.yaml");
  EXPECT_EQ(s.n(), 6);
  EXPECT_EQ(s.formation.size(), 5u);
  EXPECT_EQ(s.record_every, 5);
}

TEST(LoadScenario, EveryKeyIsRead) {
  const Scenario s = load_scenario_string(R"(
robots: [[0, 0], [-4, 2, 0.5]]
formation: []
reference: [{v: [0.1, -0.2]}]
law: {name: adaptive, kd: 20, k: 2}
reading: exact
limits: {v_max: .inf, saturation: norm}
time: {dt: 0.02, duration: 10}
metrics: {threshold: 0.1}
record: {every: 0}
plant: {model: swerve, wheelbase: 0.6, track: 0.4, wheel_speed_max: 2, steer_rate_max: 5, k_theta: 3}
seed: 18446744073709551615
network:
  default: "delay 20ms"
  links: {"0->1": "loss 1%"}
  windows: [{from: 1, to: 2, links: all, spec: "loss 100%"}]
)");
  EXPECT_EQ(s.n(), 1);
  EXPECT_EQ(s.robots[0].theta, 0.0);
  EXPECT_EQ(s.robots[1].theta, 0.5);
  EXPECT_TRUE(std::isinf(s.reference[0].until));
  EXPECT_EQ(s.law.kind, core::LawKind::kAdaptive);
  EXPECT_EQ(s.law.kd, 20.0);
  EXPECT_EQ(s.reading, core::Reading::kExact);
  EXPECT_TRUE(std::isinf(s.limits.v_max));
  EXPECT_EQ(s.limits.saturation, core::SaturationKind::kNorm);
  EXPECT_EQ(s.record_every, 0);
  EXPECT_EQ(s.plant, core::PlantKind::kSwerve);
  EXPECT_EQ(s.swerve.geometry.track, 0.4);
  EXPECT_EQ(s.seed, 18446744073709551615ULL);
  EXPECT_EQ(s.network.default_spec, "delay 20ms");
  ASSERT_EQ(s.network.windows.size(), 1u);
  EXPECT_TRUE(s.network.windows[0].links.empty());  // all
}

TEST(LoadScenario, ChainGenerator) {
  // chain: robot 0 at the origin, the leader at `leader`, each follower 4 m behind the
  // previous robot, n - 1 identical links.
  const Scenario s = load_scenario_string("chain: {n: 4, spacing: 1.5, psi: 3.14159}");
  ASSERT_EQ(s.n(), 4);
  EXPECT_EQ(s.robots[0].x, 0.0);
  EXPECT_EQ(s.robots[1].x, -4.0);
  EXPECT_EQ(s.robots[1].y, 2.0);
  EXPECT_EQ(s.robots[4].x, -16.0);
  EXPECT_EQ(s.robots[4].y, 2.0);
  ASSERT_EQ(s.formation.size(), 3u);
  EXPECT_EQ(s.formation[2].L, 1.5);
  EXPECT_EQ(s.formation[2].psi, 3.14159);
  // With the defaults it is the paper's chain.
  expect_equal(load_scenario_string("chain: {}"), Scenario{});
  // core::paper_chain is the generator with the key's defaults.
  Scenario c;
  core::paper_chain(c, 7);
  expect_equal(load_scenario_string("chain: {n: 7}"), c);
  expect_rejected("chain: {n: 3}\nrobots: [[0, 0, 0], [1, 1, 0]]", "chain", "robots");
  expect_rejected("chain: {n: 0}", "chain.n", "0");
}

TEST(LoadScenario, ExactMessages) {
  EXPECT_EQ(error_of("law: {q: -1}"), "scenario.yaml:1:10: law.q = -1 (must be a finite number > 0)");
  EXPECT_EQ(error_of("law: {gain: 2}"),
            "scenario.yaml:1:7: unknown key \"law.gain\" (allowed: name, q, k, kd, beta, vtrack, schedule)");
  EXPECT_EQ(error_of("time: {dt: fast}"), "scenario.yaml:1:12: time.dt = \"fast\" (expected a number)");
  EXPECT_EQ(error_of("reading: fast"),
            "scenario.yaml:1:10: reading = \"fast\" (allowed: delayed | exact)");
  EXPECT_EQ(error_of("", {"law.gain=3"}),
            "--set law.gain=3: unknown key \"law.gain\" (allowed: name, q, k, kd, beta, vtrack, schedule)");
}

TEST(LoadScenario, UnknownKeysAtEveryLevel) {
  expect_rejected("gain: 1", "\"gain\"", "allowed: robots");
  expect_rejected("law: {name: coupled, gain: 2}", "law.gain", "allowed: name, q, k, kd, beta, vtrack");
  expect_rejected("limits: {vmax: 2}", "limits.vmax", "allowed: v_max, saturation");
  expect_rejected("time: {step: 2}", "time.step", "allowed: dt, duration");
  expect_rejected("metrics: {thr: 2}", "metrics.thr", "allowed: threshold");
  expect_rejected("record: {each: 2}", "record.each", "allowed: every");
  expect_rejected("plant: {mass: 2}", "plant.mass", "allowed: model");
  expect_rejected("chain: {count: 2}", "chain.count", "allowed: n");
  expect_rejected("network: {delay: 2}", "network.delay", "allowed: default, links, windows");
  expect_rejected("formation: [{L: 1, psi: 0, phi: 2}]", "formation[0].phi", "allowed: L, psi");
  expect_rejected("reference: [{until: 1, v: [0, 0], a: 1}, {v: [0, 0]}]", "reference[0].a",
                  "allowed: until, v");
  expect_rejected("network: {windows: [{from: 0, to: 1, spec: x, when: 2}]}",
                  "network.windows[0].when", "allowed: from, to, links, spec");
}

TEST(LoadScenario, WrongTypes) {
  expect_rejected("time: {dt: fast}", "time.dt", "\"fast\"");
  expect_rejected("time: {dt: \"0.01\"}", "time.dt", "\"0.01\"");
  expect_rejected("time: [0.01, 80]", "time", "[0.01, 80]");
  expect_rejected("law: {k: [1, 2]}", "law.k", "[1, 2]");
  expect_rejected("law: {q: true}", "law.q", "true");
  expect_rejected("robots: [[0, 0, 0], [a, 2, 0]]", "robots[1][0]", "\"a\"");
  expect_rejected("robots: [[0, 0, 0], [1]]", "robots[1]", "[1]");
  expect_rejected("robots: 3", "robots", "3");
  expect_rejected("record: {every: 1.5}", "record.every", "1.5");
  expect_rejected("record: {every: -1}", "record.every", "-1");
  expect_rejected("seed: -3", "seed", "-3");
  expect_rejected("reference: [{until: 1, v: 0.3}, {v: [0, 0]}]", "reference[0].v", "0.3");
  expect_rejected("network: {default: [1, 2]}", "network.default", "[1, 2]");
}

TEST(LoadScenario, OutOfRangeValues) {
  expect_rejected("law: {q: -1}", "law.q", "-1");
  expect_rejected("law: {q: 0}", "law.q", "0");
  expect_rejected("law: {q: .inf}", "law.q", ".inf");
  expect_rejected("law: {k: 0}", "law.k", "0");
  expect_rejected("law: {k: -0.5}", "law.k", "-0.5");
  expect_rejected("law: {name: adaptive, kd: 0}", "law.kd", "0");
  expect_rejected("time: {dt: 0}", "time.dt", "0");
  expect_rejected("time: {dt: -0.01}", "time.dt", "-0.01");
  expect_rejected("time: {dt: 0.1, duration: 0.01}", "time.duration", "0.01");
  expect_rejected("metrics: {threshold: 0}", "metrics.threshold", "0");
  expect_rejected("limits: {v_max: 0}", "limits.v_max", "0");
  expect_rejected("formation: [{L: -1, psi: 0}]", "formation[0].L", "-1");
  expect_rejected("plant: {model: swerve, track: 0}", "plant.track", "0");
  expect_rejected("reference: [{until: 20, v: [0, 0]}, {until: 10, v: [0, 0]}, {v: [0, 0]}]",
                  "reference[1].until", "10");
  expect_rejected("reference: [{v: [0, 0]}, {v: [0, 0]}]", "reference[0].until", "missing");
}

TEST(LoadScenario, FewerFormationLinksThanFollowers) {
  expect_rejected("robots: [[0, 0, 0], [-4, 2, 0], [-8, 2, 0], [-12, 2, 0]]", "formation",
                  "1 link(s) for 2 followers");
}

TEST(LoadScenario, BadNames) {
  expect_rejected("reading: instant", "reading", "\"instant\"");
  expect_rejected("law: {name: pid}", "law.name", "\"pid\"");
  expect_rejected("limits: {saturation: box}", "limits.saturation", "\"box\"");
  expect_rejected("plant: {model: tank}", "plant.model", "\"tank\"");
  expect_rejected("network: {links: {\"3->1\": loss 1%}}", "network.links.3->1", "\"3->1\"");
  expect_rejected("network: {links: {\"2->3\": loss 1%}}", "network.links.2->3", "\"2->3\"");
  expect_rejected("network: {windows: [{from: 0, to: 1, links: [\"1-2\"], spec: x}]}",
                  "network.windows[0].links[0]", "\"1-2\"");
  expect_rejected("network: {windows: [{from: 2, to: 1, spec: x}]}", "network.windows[0].to", "1");
}

TEST(LoadScenario, YamlSyntaxErrorIsOneLineWithItsPlace) {
  const std::string msg = error_of("law: {q: 5\ntime: {dt: 1}");
  EXPECT_EQ(msg.rfind("scenario.yaml:", 0), 0u) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(LoadScenario, MissingFile) {
  EXPECT_THROW((void)load_scenario("/nonexistent/x.yaml"), std::invalid_argument);
}

TEST(LoadScenario, FallbackSilentAfter) {
  EXPECT_EQ(load_scenario_string("").fallback.silent_after, core::FallbackPolicy{}.silent_after);
  EXPECT_EQ(load_scenario_string("fallback: {silent_after: 100}").fallback.silent_after, 100);
  EXPECT_EQ(load_scenario_string("fallback: {silent_after: 0}").fallback.silent_after, 0);
  EXPECT_EQ(load_scenario_string("", {"fallback.silent_after=25"}).fallback.silent_after, 25);
  EXPECT_NE(error_of("fallback: {silent_after: -1}").find("fallback.silent_after"), std::string::npos);
  EXPECT_NE(error_of("fallback: {silent_after: 2.5}").find("fallback.silent_after"), std::string::npos);
  EXPECT_NE(error_of("fallback: {after: 3}").find("unknown key \"fallback.after\""), std::string::npos);
}

TEST(LoadScenario, RealtimeRates) {
  const Scenario d = load_scenario_string("");
  EXPECT_EQ(d.realtime.control_hz, 50.0);
  EXPECT_EQ(d.realtime.plant_hz, 200.0);
  const Scenario s = load_scenario_string("realtime: {control_hz: 25, plant_hz: 100}");
  EXPECT_EQ(s.realtime.control_hz, 25.0);
  EXPECT_EQ(s.realtime.plant_hz, 100.0);
  const Scenario o = load_scenario_string("realtime: {control_hz: 25}", {"realtime.plant_hz=50"});
  EXPECT_EQ(o.realtime.control_hz, 25.0);
  EXPECT_EQ(o.realtime.plant_hz, 50.0);
  EXPECT_EQ(load_scenario_string("", {"realtime.plant_hz=50"}).realtime.control_hz, 50.0);
  EXPECT_NE(error_of("realtime: {plant_hz: 0}").find("realtime.plant_hz"), std::string::npos);
  EXPECT_NE(error_of("realtime: {control_hz: -5}").find("realtime.control_hz"), std::string::npos);
  EXPECT_NE(error_of("realtime: {control_hz: fast}").find("realtime.control_hz"), std::string::npos);
  EXPECT_NE(error_of("realtime: {hz: 3}").find("unknown key \"realtime.hz\""), std::string::npos);
  EXPECT_NE(error_of("", {"realtime.plant_hz=0"}).find("--set realtime.plant_hz=0"), std::string::npos);
  EXPECT_EQ(d.realtime.priority, 0);
  EXPECT_EQ(load_scenario_string("realtime: {priority: 20}").realtime.priority, 20);
  EXPECT_EQ(load_scenario_string("", {"realtime.priority=98"}).realtime.priority, 98);
  EXPECT_NE(error_of("realtime: {priority: 99}").find("realtime.priority"), std::string::npos);
  EXPECT_NE(error_of("realtime: {priority: -1}").find("realtime.priority"), std::string::npos);
  EXPECT_NE(error_of("realtime: {priority: 2.5}").find("realtime.priority"), std::string::npos);
  EXPECT_NE(error_of("realtime: {priority: high}").find("realtime.priority"), std::string::npos);
}

TEST(Overrides, SetValuesParsedAsYaml) {
  const Scenario s = load_scenario_string(
      kIssueExample, {"law.q=10", "law.name=adaptive", "reading=exact", "robots=[[0,0,0],[-4,2,0]]",
                      "time.dt=0.02", "seed=42", "limits.saturation=norm"});
  EXPECT_EQ(s.law.q, 10.0);
  EXPECT_EQ(s.law.kind, core::LawKind::kAdaptive);
  EXPECT_EQ(s.reading, core::Reading::kExact);
  EXPECT_EQ(s.n(), 1);
  EXPECT_EQ(s.dt, 0.02);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.limits.saturation, core::SaturationKind::kNorm);
}

TEST(Overrides, LaterSetWins) {
  EXPECT_EQ(load_scenario_string("", {"law.q=2", "law.q=3"}).law.q, 3.0);
}

TEST(Overrides, IndexedPathsEditTheDefaultsWhenTheFileLeavesThemOut) {
  // formation is not in the file: [0].psi edits the default link, L stays 1.0.
  const Scenario s = load_scenario_string("time: {dt: 0.01}", {"formation[0].psi=0", "reference[2].v=[0.1, 0]",
                                                                "robots[1][1]=3"});
  ASSERT_EQ(s.formation.size(), 1u);
  EXPECT_EQ(s.formation[0].L, 1.0);
  EXPECT_EQ(s.formation[0].psi, 0.0);
  EXPECT_EQ(s.reference.size(), 3u);
  EXPECT_EQ(s.reference[2].v.x(), 0.1);
  EXPECT_EQ(s.reference[1].v.y(), 0.3);
  EXPECT_EQ(s.robots[1].y, 3.0);
  EXPECT_EQ(s.robots[2].x, -8.0);
}

TEST(Overrides, ChainPathsCreateTheSection) {
  EXPECT_EQ(load_scenario_string("law: {q: 1}", {"chain.n=5"}).n(), 5);
  EXPECT_EQ(load_scenario_string("", {"chain.leader=[1, 2]"}).robots[1].x, 1.0);
  EXPECT_EQ(error_of(kIssueExample, {"chain.n=5"}),
            "--set chain.n=5: chain cannot be combined with robots or formation (chain generates both)");
}

TEST(Overrides, NetworkPaths) {
  const Scenario s = load_scenario_string(
      "", {"network.default=delay 10ms", "network.links.2->1=loss 5%",
           "network.windows[0]={from: 10, to: 20, links: [\"1->2\"], spec: loss 100%}"});
  EXPECT_EQ(s.network.default_spec, "delay 10ms");
  EXPECT_EQ(s.network.links.at("2->1"), "loss 5%");
  ASSERT_EQ(s.network.windows.size(), 1u);
  EXPECT_EQ(s.network.windows[0].links, std::vector<std::string>{"1->2"});
  EXPECT_EQ(s.network.windows[0].spec, "loss 100%");
}

TEST(Overrides, BadPathsAreRejected) {
  expect_rejected("", "law.gain", "--set law.gain=3", {"law.gain=3"});
  expect_rejected("", "\"bogus\"", "--set bogus=1", {"bogus=1"});
  expect_rejected("", "law.q", "--set law.q.x=1", {"law.q.x=1"});
  expect_rejected("", "law", "--set law[0]=1", {"law[0]=1"});
  expect_rejected("", "formation[0].phi", "--set formation[0].phi=1", {"formation[0].phi=1"});
  expect_rejected("", "law.q", "expected key.path=value", {"law.q"});
  expect_rejected("", "formation[5]", "out of range", {"formation[5].L=1"});
  expect_rejected("", "law.q", "not valid YAML", {"law.q=[1"});
}

TEST(Overrides, ValueErrorsNameTheSet) {
  EXPECT_EQ(error_of(kIssueExample, {"law.q=-1"}),
            "--set law.q=-1: law.q = -1 (must be a finite number > 0)");
  EXPECT_EQ(error_of(kIssueExample, {"reading=fast"}),
            "--set reading=fast: reading = \"fast\" (allowed: delayed | exact)");
  // A file error is still the file's, even with unrelated --set.
  EXPECT_EQ(error_of("law: {q: 0}", {"time.dt=0.1"}),
            "scenario.yaml:1:10: law.q = 0 (must be a finite number > 0)");
}

// A file with several mistakes gets all of them at once, one line each with its line and
// column (1-based, counted by hand below), in the file's order: wrong values, unknown
// keys, a bad list item and a rule between keys.
TEST(LoadScenario, EveryMistakeAtOnceWithItsPlace) {
  const std::string yaml =
      "law: {name: coupled, q: -1}\n"                  // -1 at column 25
      "time: {dt: 0.1, duration: 0.01}\n"              // 0.01 at column 27: duration < dt
      "limits: {vmax: 2}\n"                            // vmax at column 10
      "robots: [[0, 0, 0], [a, 2, 0], [-8, 2, 0]]\n"   // a at column 22
      "reading: fast\n";                               // fast at column 10
  EXPECT_EQ(error_of(yaml),
            "scenario.yaml:1:25: law.q = -1 (must be a finite number > 0)\n"
            "scenario.yaml:2:27: time.duration = 0.01 (must be >= time.dt)\n"
            "scenario.yaml:3:10: unknown key \"limits.vmax\" (did you mean \"v_max\"? allowed: v_max, saturation)\n"
            "scenario.yaml:4:22: robots[1][0] = \"a\" (expected a number)\n"
            "scenario.yaml:5:10: reading = \"fast\" (allowed: delayed | exact)");
}

TEST(LoadScenario, MistakesOfTheFileAndOfTheSetsTogether) {
  EXPECT_EQ(error_of("law: {q: -1}\n", {"time.dt=fast"}),
            "scenario.yaml:1:10: law.q = -1 (must be a finite number > 0)\n"
            "--set time.dt=fast: time.dt = \"fast\" (expected a number)");
}

TEST(LoadScenario, ManyMistakesAreCappedWithACount) {
  std::string yaml = "robots: [[0, 0, 0]";
  for (int i = 0; i < 25; ++i) yaml += ", [x, 0, 0]";
  yaml += "]\nformation: [";
  for (int i = 0; i < 24; ++i) yaml += std::string(i ? ", " : "") + "{L: 1, psi: 0}";
  yaml += "]\n";
  const std::string msg = error_of(yaml);
  EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 20) << msg;
  EXPECT_EQ(msg.rfind("scenario.yaml:1:22: robots[1][0] = \"x\"", 0), 0u) << msg;
  EXPECT_NE(msg.find("\nscenario.yaml: ... and 5 more mistakes"), std::string::npos) << msg;
}

// A key with a mistake keeps its default, so a rule between it and a key of its section
// is not also reported (it would blame the default, not the file).
TEST(LoadScenario, NoRuleMistakeBesideAKeyThatIsWrongItself) {
  EXPECT_EQ(error_of("time: {dt: fast, duration: 0.001}"),
            "scenario.yaml:1:12: time.dt = \"fast\" (expected a number)");
  EXPECT_EQ(error_of("time: {dt: 0.1, duration: 0.001}"),
            "scenario.yaml:1:27: time.duration = 0.001 (must be >= time.dt)");
}

Scenario unusual_scenario() {
  Scenario s;
  s.robots = {{0.1, -0.2, 0.3}, {-4.000000000000001, 2.0, -0.0}, {1.0 / 3.0, 1e-300, 0}, {5, 6, 7}};
  s.formation = {{1.1, 0.1}, {2.0 / 3.0, -3.141592653589793}};
  s.reference = {{0.7, core::Vec2(0.1, 0.2)}, {std::numeric_limits<double>::infinity(), core::Vec2(-0.3, 1e-17)}};
  s.law = {core::LawKind::kBaseline, 0.7, 1.3, 12.5};
  s.reading = core::Reading::kExact;
  s.limits = {std::numeric_limits<double>::infinity(), core::SaturationKind::kNorm};
  s.dt = 0.001;
  s.duration = 12.345;
  s.threshold = 0.0123;
  s.record_every = 7;
  s.plant = core::PlantKind::kSwerve;
  s.swerve.geometry = {0.61, 0.42};
  s.swerve.wheel_speed_max = 2.5;
  s.swerve.steer_rate_max = 7.5;
  s.swerve.k_theta = 0.25;
  s.seed = 123456789012345ULL;
  s.fallback.silent_after = 100;
  s.realtime = {33.3, 1.0 / 7.0};
  s.network.default_spec = "delay 50ms 10ms 25% distribution normal loss gemodel 1% 30%";
  s.network.links = {{"2->1", "loss 5% \"quoted\""}, {"0->1", ""}};
  s.network.windows = {{10, 20, {}, "loss 100%"}, {30.5, 31, {"1->2", "3->2"}, "delay 1s"}};
  return s;
}

TEST(RoundTrip, YamlEchoReloadsBitForBit) {
  const Scenario s = unusual_scenario();
  s.validate();
  expect_equal(load_scenario_string(scenario_to_yaml(s)), s);
  expect_equal(load_scenario_string(scenario_to_yaml(Scenario{})), Scenario{});
}

TEST(RoundTrip, JsonEchoReloadsBitForBit) {
  const Scenario s = unusual_scenario();
  expect_equal(load_scenario_string(scenario_to_json(s).dump(2)), s);
  expect_equal(load_scenario_string(scenario_to_json(Scenario{}).dump()), Scenario{});
}

TEST(Schema, IndexOverflowIsAnErrorNotAWrap) {
  expect_rejected("", "formation[18446744073709551616]", "out of range", {"formation[18446744073709551616].L=2"});
  expect_rejected("", "formation[18446744073709551615]", "out of range", {"formation[18446744073709551615].L=2"});
}

TEST(Schema, TinyDtIsRejectedNotZeroSteps) {
  expect_rejected("time: {dt: 1e-20, duration: 80}", "time.duration", "at most 2e9 steps");
  Scenario s;
  s.dt = 1e-300;
  EXPECT_GT(s.steps(), 2'000'000'000);  // no llround overflow to 0 or negative
}

TEST(Schema, DirectoryAndEmptyFileAreRejected) {
  const auto dir = std::filesystem::temp_directory_path() / "cefc_schema_test";
  std::filesystem::create_directories(dir);
  EXPECT_NE(error_of_file(dir.string()).find("is a directory"), std::string::npos);
  std::ofstream(dir / "empty.yaml") << "# only a comment\n";
  EXPECT_NE(error_of_file((dir / "empty.yaml").string()).find("no scenario keys"), std::string::npos);
  std::ofstream(dir / "braces.yaml") << "{}\n";
  expect_equal(load_scenario((dir / "braces.yaml").string()), Scenario{});
  std::filesystem::remove_all(dir);
}

TEST(Schema, UnknownKeyNamesTheNearestKeys) {
  EXPECT_EQ(error_of("law: {kk: 2}"),
            "scenario.yaml:1:7: unknown key \"law.kk\" (did you mean \"k\" or \"kd\"? allowed: name, q, k, kd, beta, vtrack, schedule)");
  EXPECT_NE(error_of("raeding: exact").find("did you mean \"reading\""), std::string::npos);
  EXPECT_NE(error_of("", {"realtime.control_hzz=3"}).find("did you mean \"control_hz\""), std::string::npos);
}

TEST(Schema, CheckReturnsStructuredErrors) {
  Scenario s;
  s.law.q = -1;
  s.formation[0].L = -2;
  const auto errors = s.check();
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0].key, "formation[0].L");
  EXPECT_EQ(errors[0].value, "-2");
  EXPECT_EQ(errors[0].rule, "must be a finite number >= 0");
  EXPECT_EQ(errors[1].key, "law.q");
  EXPECT_EQ(core::to_string(errors[1]), "law.q = -1 (must be a finite number > 0)");
  EXPECT_TRUE(Scenario{}.check().empty());
}

// Every settable key of the table is reachable by --set and survives both echoes.
TEST(Schema, EveryTableKeyIsSettableAndEchoed) {
  const Scenario d;
  for (const auto& p : core::schema::params()) {
    if (!p.get || p.type == core::schema::Type::kLinkMap) continue;
    std::string key = p.key;
    const auto b = key.find("[]");
    if (b != std::string::npos) key.replace(b, 2, "[0]");
    if (key.rfind("network.windows[0]", 0) == 0) continue;  // needs the whole window
    const std::string value = core::schema::value_text(p.get(d, 0));
    const Scenario s = load_scenario_string("", {key + "=" + (value == "inf" ? ".inf" : value)});
    expect_equal(load_scenario_string(scenario_to_yaml(s)), s);
    expect_equal(load_scenario_string(scenario_to_json(s).dump()), s);
  }
}

TEST(Schema, DocsScenarioMdIsTheGeneratedOne) {
  const std::string path = CEFC_SOURCE_DIR "/docs/scenario.md";
  const std::string generated = scenario_reference_md();
  if (const char* r = std::getenv("CEFC_REGENERATE_DOCS"); r && std::string(r) == "1") {
    std::ofstream(path) << generated;
  }
  std::ifstream in(path);
  std::stringstream committed;
  committed << in.rdbuf();
  EXPECT_EQ(committed.str(), generated)
      << "docs/scenario.md differs from the table: CEFC_REGENERATE_DOCS=1 ctest --test-dir build -R Schema.Docs";
}

}  // namespace
}  // namespace cefc::io
