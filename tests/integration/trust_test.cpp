// Trust inside the grant (issue 16, docs/security.md "What a valid identity can still
// do"): each attack on loopback with a hostile participant this test starts, asserting
// what the robots did (final errors, the commands the plant applied per robot), what the
// processes counted and the exit code (5 for an attack):
//   1. robot 3's real identity (secure run) commands robot 1 from robot/3 at 1 kHz with
//      ticks copied from robot 3's poses: the plant drops every one
//      (foreign_partition_commands), robot 1 stays in formation;
//   2. a forged PoseMeasurement for robot 1 with tick 10^12 at 20 Hz (plain run): agent 1
//      drops it (foreign_poses), never calls the plant silent, the chain forms;
//   3. RobotState of 300 000 distinct robot ids in robot/1 (plain run): agent 2's
//      admission drops them before they cost memory (RSS < 60 MB), the chain forms;
//   4. robot 3's real identity floods robot/3 with robot 3's states (secure run): robot
//      2 never re-pins robot 3's writer (writer_restarts 0), stays in formation;
//   5. a second cefc-agent --id 2 (another formation) joins mid-run: the plant applies
//      none of its commands (foreign_commands), robot 2 stays in formation; two plants
//      for the same robots before the start: both refuse, no robot moved;
//      two agents for one robot before the start: the plant refuses, no robot moved;
//   6. a plant and agents that parsed different scenarios: the plant refuses to start,
//      naming both method hashes and the agent; no robot moved.
// Domains 60-67. No process outlives a test: every one is a child of a
// runtime::ProcessSupervisor the test owns.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/method_hash.hpp"
#include "io/scenario_io.hpp"
#include "io/trajectory_csv.hpp"
#include "keystore_support.hpp"
#include "run_test_support.hpp"
#include "safety_support.hpp"

namespace cefc::it {
namespace {

using std::chrono::milliseconds;
const std::string kAgent = CEFC_IT_AGENT;
const std::string kPlant = CEFC_IT_PLANT;

// |e| of robot i's last recorded row.
double final_error(const fs::path& out, int i) {
  const auto rows = io::read_trajectory_csv(out / ("robot_" + std::to_string(i) + ".csv"));
  return rows.empty() ? 1e9 : rows.back().e.norm();
}

std::int64_t plant_event(const nlohmann::json& plant, const char* kind) {
  return plant["safety"]["events"].value(kind, std::int64_t{-1});
}

// VmRSS of `pid` [MB] (0 when it cannot be read: the process is gone).
double rss_mb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

// 1. Secure realtime run of 3 robots; robot 3's valid identity publishes, in its own
// partition robot/3 (its grant), VelocityCommand{robot_id 1} at 1 kHz for 10 s with the
// ticks of robot 3's poses (what the realtime guard would accept). Its writer is not
// robot 1's partition's: every command is dropped before it reaches the guard.
TEST(Trust, RobotThreesIdentityCannotCommandRobotOne) {
  TempDir dir("trust_cmd");
  runtime::ProcessSupervisor sup;
  const int domain = 60;
  const double duration = 20.0;
  const fs::path ks = make_keystore(sup, dir.path());
  const fs::path xml = enclave_config(sup, dir.path(), ks, "robot_3", domain);
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(3, duration));
  const fs::path out = dir.path() / "run";
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "realtime", {"--secure", ks.string()});
  wait_rows(out / "robot_1.csv", 50);
  const fs::path hlog = dir.path() / "hostile.log";
  const auto ex = run_to_end(sup, "hostile",
                             {kHostile, "--domain", std::to_string(domain), "--dds-config", xml.string(), "--mode",
                              "realtime", "--kind", "command", "--robot", "3", "--claim", "1", "--follow-poses",
                              "--vx", "-0.9", "--vy", "0.9", "--count", "10000", "--period-us", "1000"},
                             hlog, milliseconds(60000));
  ASSERT_TRUE(ex.ok()) << ex.describe() << " " << file_text(hlog);
  EXPECT_NE(file_text(hlog).find("matched 1"), std::string::npos) << file_text(hlog);  // the plant read it
  ASSERT_TRUE(sup.wait(run, milliseconds(120000))) << "cefc run did not finish";
  EXPECT_EQ(sup.child(run).exit->code, 5) << file_text(dir.path() / "run.log");

  const auto plant = read_json(out / "plant.json");
  const std::int64_t dropped = plant_event(plant, "foreign_partition_commands");
  const std::int64_t applied1 = plant["command_counts"].value("1", std::int64_t{-1});
  const double e1 = final_error(out, 1);
  std::printf("robot 3's identity commanding robot 1 (secure, 10000 sent at 1 kHz): foreign_partition_commands %lld, "
              "robot 1's commands applied %lld, final |e_1| %.4f m, exit %d\n",
              static_cast<long long>(dropped), static_cast<long long>(applied1), e1, sup.child(run).exit->code);
  EXPECT_GE(dropped, 5000) << plant["safety"].dump(2);  // best effort: a loaded host loses a few
  EXPECT_LE(dropped, 10000);
  // Robot 1 got only its own agent's commands (one per 20 ms period, about 1000 in 20 s).
  EXPECT_LE(applied1, static_cast<std::int64_t>(1.1 * 50.0 * duration)) << plant.dump(2);
  EXPECT_EQ(plant["safety"]["robots"]["1"].value("implausible_command_rate", -1), 0);
  for (int i = 1; i <= 3; ++i) EXPECT_LT(final_error(out, i), 0.05) << "robot " << i << " not in formation";
  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["events"]["totals"]["by_kind"].value("foreign_partition_commands", std::int64_t{-1}), dropped);
  expect_nothing_left(out, sup);
}

// 2. Plain realtime run; a PoseMeasurement for robot 1 with tick 10^12 at 20 Hz for 3 s
// in robot/1 (the plant's pose writer is the only one agent 1 uses): agent 1 keeps
// taking the real poses, is never silent, the chain forms; an attack, exit 5.
TEST(Trust, AForgedPoseFarAheadNeitherSilencesTheAgentNorMovesTheRobot) {
  TempDir dir("trust_pose");
  runtime::ProcessSupervisor sup;
  const int domain = 64;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(14.0));
  const fs::path out = dir.path() / "run";
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "realtime");
  wait_rows(out / "robot_1.csv", 50);
  const auto ex = run_to_end(sup, "hostile", hostile(out, domain, "realtime",
                             {"--kind", "pose", "--robot", "1", "--tick", "1000000000000", "--fixed-tick", "--x", "50",
                              "--y", "50", "--count", "60", "--period-us", "50000"}),
                             dir.path() / "hostile.log", milliseconds(30000));
  ASSERT_TRUE(ex.ok()) << ex.describe() << " " << file_text(dir.path() / "hostile.log");
  ASSERT_TRUE(sup.wait(run, milliseconds(120000))) << "cefc run did not finish";
  EXPECT_EQ(sup.child(run).exit->code, 5) << file_text(dir.path() / "run.log");
  const auto a1 = agent_json(out, 1);
  const auto& ev = a1["events"];
  std::printf("forged pose far ahead (60 sent at 20 Hz): agent 1 foreign_poses %lld, implausible_poses %lld, "
              "plant_silent %lld, exit %d; final |e_1| %.4f, |e_2| %.4f m\n",
              static_cast<long long>(ev.value("foreign_poses", std::int64_t{-1})),
              static_cast<long long>(ev.value("implausible_poses", std::int64_t{-1})),
              static_cast<long long>(ev.value("plant_silent", std::int64_t{-1})), a1["exit_code"].get<int>(),
              final_error(out, 1), final_error(out, 2));
  EXPECT_GE(ev.value("foreign_poses", std::int64_t{0}), 50) << a1.dump(2);
  EXPECT_EQ(ev.value("plant_silent", -1), 0) << a1.dump(2);
  EXPECT_EQ(a1["exit_code"].get<int>(), 0);
  for (int i = 1; i <= 2; ++i) EXPECT_LT(final_error(out, i), 0.05) << "robot " << i << " not in formation";
  expect_nothing_left(out, sup);
}

// 3. Plain realtime run; RobotState of up to 300 000 distinct robot ids (1000 ..) in
// robot/1, which agent 2 reads, as fast as the hostile can for at most 20 s (a bound on
// the work, not on the host's speed: the test counts what was written). None is a
// neighbour's id, so agent 2's admission drops each before an instance is made. Before
// the readers had resource limits its RSS grew 0.55-1 kB per key (175-310 MB for
// 300 000); the test allows 10 MB + 0.1 kB per key written. The chain forms; an attack
// (foreign_robot_samples), exit 5.
TEST(Trust, AFloodOfThreeHundredThousandKeysCostsTheAgentNoMemory) {
  TempDir dir("trust_keys");
  runtime::ProcessSupervisor sup;
  const int domain = 65;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(30.0));
  const fs::path out = dir.path() / "run";
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "realtime");
  wait_rows(out / "robot_2.csv", 50);
  const pid_t agent2 = pid_of(out, "agent_2");
  ASSERT_GT(agent2, 0);
  const double before = rss_mb(agent2);
  const size_t h = sup.spawn("hostile", hostile(out, domain, "realtime",
                             {"--kind", "state", "--robot", "1", "--claim", "1000", "--distinct-keys", "--x", "1",
                              "--y", "1", "--count", "300000", "--period-us", "0", "--max-ms", "20000"}),
                             dir.path() / "hostile.log");
  // Every 100 ms while it floods (until it reports what it wrote: its own bound is 20 s;
  // 60 s only keeps a stuck hostile from hanging the test), and for 2 s after. Then it is
  // stopped: with 300 000 instances its DDS teardown alone took 200 s once, which is the
  // hostile's cost, not agent 2's.
  const fs::path hlog = dir.path() / "hostile.log";
  double peak = before;
  const auto end = std::chrono::steady_clock::now() + milliseconds(60000);
  while (file_text(hlog).find("hostile: ") == std::string::npos && !sup.wait(h, milliseconds(100))) {
    peak = std::max(peak, rss_mb(agent2));
    ASSERT_LT(std::chrono::steady_clock::now(), end) << "the hostile wrote for more than 60 s: " << file_text(hlog);
  }
  for (int k = 0; k < 20; ++k) {
    peak = std::max(peak, rss_mb(agent2));
    std::this_thread::sleep_for(milliseconds(100));
  }
  sup.stop(h, milliseconds(2000));
  const std::string log = file_text(hlog);
  EXPECT_NE(log.find("matched 1"), std::string::npos) << log;  // agent 2 read it
  const size_t at = log.find(" x");
  ASSERT_NE(at, std::string::npos) << log;
  const long written = std::stol(log.substr(at + 2));
  ASSERT_TRUE(sup.wait(run, milliseconds(120000))) << "cefc run did not finish";
  EXPECT_EQ(sup.child(run).exit->code, 5) << file_text(dir.path() / "run.log");
  const auto a2 = agent_json(out, 2);
  const std::int64_t foreign = a2["events"].value("foreign_robot_samples", std::int64_t{-1});
  std::printf("%ld keys into robot/1: agent 2 RSS %.1f MB before, %.1f MB peak; foreign_robot_samples %lld; "
              "final |e_1| %.4f, |e_2| %.4f m\n",
              written, before, peak, static_cast<long long>(foreign), final_error(out, 1), final_error(out, 2));
  ASSERT_GE(written, 20000) << "too few keys written to measure anything: " << log;
  EXPECT_LT(peak - before, 10.0 + 1e-4 * static_cast<double>(written)) << "agent 2's memory grew with the keys";
  EXPECT_LT(peak, 60.0) << "agent 2's RSS above the issue's bound";
  EXPECT_GT(foreign, written / 3) << a2.dump(2);  // best effort on a loaded host: most arrive
  EXPECT_EQ(a2["exit_code"].get<int>(), 0);
  for (int i = 1; i <= 2; ++i) EXPECT_LT(final_error(out, i), 0.05) << "robot " << i << " not in formation";
  expect_nothing_left(out, sup);
}

// 4. Secure realtime run of 3 robots; robot 3's real identity, from a second
// participant, floods robot/3 with RobotState of robot 3 (plausible, in its grant) as
// fast as it can, 279 000 samples. Robot 2 admits only robot 3's pinned writer: the
// flood never pushes the real samples out, the real writer is never lost to it, and the
// flood's writer (which announced nothing) could not be pinned if it were.
TEST(Trust, AFloodInsideTheGrantCannotMoveThePin) {
  TempDir dir("trust_flood");
  runtime::ProcessSupervisor sup;
  const int domain = 66;
  const fs::path ks = make_keystore(sup, dir.path());
  const fs::path xml = enclave_config(sup, dir.path(), ks, "robot_3", domain);
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(3, 20.0));
  const fs::path out = dir.path() / "run";
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "realtime", {"--secure", ks.string()});
  wait_rows(out / "robot_2.csv", 50);
  const auto ex = run_to_end(sup, "hostile",
                             {kHostile, "--domain", std::to_string(domain), "--dds-config", xml.string(), "--mode",
                              "realtime", "--kind", "state", "--robot", "3", "--x", "0.5", "--y", "-1.0", "--count",
                              "279000", "--period-us", "0"},
                             dir.path() / "hostile.log", milliseconds(60000));
  ASSERT_TRUE(ex.ok()) << ex.describe() << " " << file_text(dir.path() / "hostile.log");
  ASSERT_TRUE(sup.wait(run, milliseconds(120000))) << "cefc run did not finish";
  EXPECT_EQ(sup.child(run).exit->code, 5) << file_text(dir.path() / "run.log");
  const auto a2 = agent_json(out, 2);
  const auto& ev = a2["events"];
  std::printf("robot 3's identity flooding robot/3 (279 000 states): agent 2 foreign_writer_samples %lld, "
              "writer_restarts %lld, writer_losses %lld; final |e_2| %.4f m\n",
              static_cast<long long>(ev.value("foreign_writer_samples", std::int64_t{-1})),
              static_cast<long long>(ev.value("writer_restarts", std::int64_t{-1})),
              static_cast<long long>(ev.value("writer_losses", std::int64_t{-1})), final_error(out, 2));
  EXPECT_GT(ev.value("foreign_writer_samples", std::int64_t{0}), 50000) << a2.dump(2);
  EXPECT_EQ(ev.value("writer_restarts", -1), 0) << a2.dump(2);
  EXPECT_EQ(file_text(out / "logs" / "agent_2.log").find("restarted"), std::string::npos);
  for (int i = 1; i <= 3; ++i) EXPECT_LT(final_error(out, i), 0.05) << "robot " << i << " not in formation";
  expect_nothing_left(out, sup);
}

// 5. A second cefc-agent --id 2 on the run's scenario, domain and config mid-run (with
// another formation it would refuse to start: the plant's method hash differs, test 6):
// it matches, announces robot 2 and commands it every period. The plant keeps robot 2's
// pinned writer: every rogue command is dropped (robot 2's applied commands are its own
// agent's 50 Hz only), robot 2 stays in formation.
TEST(Trust, ASecondAgentForOneRobotChangesNothing) {
  TempDir dir("trust_second_agent");
  runtime::ProcessSupervisor sup;
  const int domain = 61;
  const double duration = 16.0;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(duration));
  const fs::path out = dir.path() / "run";
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "realtime");
  wait_rows(out / "robot_2.csv", 50);
  const size_t rogue = sup.spawn("rogue", {kAgent, "--scenario", sc.string(), "--out", (dir.path() / "rogue").string(), "--mode", "realtime",
                                           "--domain", std::to_string(domain), "--dds-config",
                                           (out / "dds.xml").string(), "--id", "2"},
                                 dir.path() / "rogue.log");
  ASSERT_TRUE(sup.wait(run, milliseconds(120000))) << "cefc run did not finish";
  sup.stop(rogue, milliseconds(3000));
  EXPECT_EQ(sup.child(run).exit->code, 5) << file_text(dir.path() / "run.log");
  const std::string rogue_log = file_text(dir.path() / "rogue.log");
  EXPECT_NE(rogue_log.find("ready:"), std::string::npos) << "the rogue agent never ran:\n" << rogue_log;

  const auto plant = read_json(out / "plant.json");
  const std::int64_t foreign = plant_event(plant, "foreign_commands");
  const std::int64_t applied2 = plant["command_counts"].value("2", std::int64_t{-1});
  std::printf("a second agent 2 mid-run: foreign_commands %lld, foreign_agent_announcements %lld, "
              "scenario_mismatches %lld, robot 2's commands applied %lld, final |e_2| %.4f m\n",
              static_cast<long long>(foreign), static_cast<long long>(plant_event(plant, "foreign_agent_announcements")),
              static_cast<long long>(plant_event(plant, "scenario_mismatches")), static_cast<long long>(applied2),
              final_error(out, 2));
  EXPECT_GT(foreign, 100) << plant["safety"].dump(2);
  EXPECT_EQ(plant_event(plant, "foreign_agent_announcements"), 1);
  EXPECT_EQ(plant_event(plant, "scenario_mismatches"), 0);
  EXPECT_LE(applied2, static_cast<std::int64_t>(1.1 * 50.0 * duration)) << plant.dump(2);
  for (int i = 1; i <= 2; ++i) EXPECT_LT(final_error(out, i), 0.05) << "robot " << i << " not in formation";
  expect_nothing_left(out, sup);
}

// 5. Two plants for the same robots on one domain before the start (started directly,
// each announcing itself at once): each sees the other and refuses to start, naming it;
// the agents started after them never step. No robot moved.
TEST(Trust, TwoPlantsForTheSameRobotsBothRefuseBeforeAnyRobotMoves) {
  TempDir dir("trust_second_plant");
  runtime::ProcessSupervisor sup;
  const int domain = 62;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(5.0));
  const fs::path xml = write_dds_config(dir.path(), domain, 8);
  const auto plant_args = [&](const std::string& name) {
    return std::vector<std::string>{kPlant, "--scenario", sc.string(), "--out", (dir.path() / name).string(),
                                    "--domain", std::to_string(domain), "--dds-config", xml.string(),
                                    "--start-timeout-ms", "20000"};
  };
  const size_t a = sup.spawn("plant_a", plant_args("a"), dir.path() / "a.log");
  const size_t b = sup.spawn("plant_b", plant_args("b"), dir.path() / "b.log");
  std::vector<size_t> agents;
  for (int i = 1; i <= 2; ++i) {
    agents.push_back(sup.spawn("agent_" + std::to_string(i),
                               {kAgent, "--scenario", sc.string(), "--out", (dir.path() / "agents").string(),
                                "--domain", std::to_string(domain), "--dds-config", xml.string(), "--id",
                                std::to_string(i)},
                               dir.path() / ("agent_" + std::to_string(i) + ".log")));
  }
  ASSERT_TRUE(sup.wait(a, milliseconds(30000)) && sup.wait(b, milliseconds(30000))) << "a plant ran on";
  for (const size_t k : agents) {
    if (!sup.wait(k, milliseconds(3000))) sup.stop(k, milliseconds(3000));  // no plant left to wait for
  }
  for (const char* name : {"a", "b"}) {
    const auto pj = read_json(dir.path() / name / "plant.json");
    const std::string log = file_text(dir.path() / (std::string(name) + ".log"));
    std::printf("two plants: plant %s exit %d, foreign_plant_announcements %lld, steps %lld\n", name,
                pj["exit_code"].get<int>(), static_cast<long long>(plant_event(pj, "foreign_plant_announcements")),
                static_cast<long long>(pj["steps"].get<std::int64_t>()));
    EXPECT_EQ(pj["exit_code"].get<int>(), 1) << log;
    EXPECT_EQ(pj["steps"].get<std::int64_t>(), 0) << log;
    EXPECT_GE(plant_event(pj, "foreign_plant_announcements"), 1) << pj.dump(2);
    EXPECT_NE(log.find("a second plant"), std::string::npos) << log;
    EXPECT_NE(log.find("refusing to start"), std::string::npos) << log;
    EXPECT_LE(rows_so_far(dir.path() / name / "robot_0.csv"), 0u);
  }
  for (int i = 1; i <= 2; ++i) {
    EXPECT_EQ(rows_so_far(dir.path() / "agents" / ("robot_" + std::to_string(i) + ".csv")), 0u) << "robot " << i;
  }
  expect_all_gone(sup);
}

// 5. Two cefc-agent --id 2 (same scenario) before the start: the plant reads two
// announcements of robot 2 and refuses to start, naming the second; no robot moved.
TEST(Trust, TwoAgentsForOneRobotBeforeTheStartAreRefused) {
  TempDir dir("trust_two_agents");
  runtime::ProcessSupervisor sup;
  const int domain = 67;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(5.0));
  const fs::path xml = write_dds_config(dir.path(), domain, 8);
  const fs::path out = dir.path() / "run";
  const auto args = [&](const std::string& exe, const fs::path& o) {
    return std::vector<std::string>{exe, "--scenario", sc.string(), "--out", o.string(), "--domain",
                                    std::to_string(domain), "--dds-config", xml.string()};
  };
  std::vector<size_t> agents;
  for (const auto& [id, o] : {std::pair{"1", out}, std::pair{"2", out}, std::pair{"2", dir.path() / "second"}}) {
    auto a = args(kAgent, o);
    a.insert(a.end(), {"--id", id});
    agents.push_back(sup.spawn("agent", a, dir.path() / ("agent_" + std::to_string(agents.size()) + ".log")));
  }
  auto p = args(kPlant, out);
  p.insert(p.end(), {"--start-timeout-ms", "20000"});
  const size_t plant = sup.spawn("plant", p, dir.path() / "plant.log");
  ASSERT_TRUE(sup.wait(plant, milliseconds(30000))) << "the plant ran on";
  for (const size_t k : agents) {
    if (!sup.wait(k, milliseconds(5000))) sup.stop(k, milliseconds(3000));  // agent 1 waits for a plant
  }
  const std::string log = file_text(dir.path() / "plant.log");
  const auto pj = read_json(out / "plant.json");
  std::printf("two agents for robot 2 before the start: plant exit %d, foreign_agent_announcements %lld, steps %lld\n",
              sup.child(plant).exit->code, static_cast<long long>(plant_event(pj, "foreign_agent_announcements")),
              static_cast<long long>(pj["steps"].get<std::int64_t>()));
  EXPECT_EQ(sup.child(plant).exit->code, 1) << log;
  EXPECT_NE(log.find("two controllers for one robot"), std::string::npos) << log;
  EXPECT_NE(log.find("refusing to start"), std::string::npos) << log;
  EXPECT_EQ(plant_event(pj, "foreign_agent_announcements"), 1) << pj.dump(2);
  EXPECT_EQ(pj["steps"].get<std::int64_t>(), 0);
  EXPECT_LE(rows_so_far(out / "robot_0.csv"), 0u);
  for (const fs::path& csv : {out / "robot_1.csv", out / "robot_2.csv", dir.path() / "second" / "robot_2.csv"}) {
    EXPECT_EQ(rows_so_far(csv), 0u) << csv;
  }
  expect_all_gone(sup);
}

// 6. The plant on one scenario, the agents started by hand on another formation: the
// plant refuses to start, naming agent and both hashes; nobody moved, every agent ends
// on the plant's stop tick before its first step.
TEST(Trust, AgentsOnAnotherScenarioAreRefusedBeforeTheRobotsMove) {
  TempDir dir("trust_mismatch");
  runtime::ProcessSupervisor sup;
  const int domain = 63;
  const fs::path sc = write_file(dir.path() / "paper.yaml", paper_yaml(5.0));
  const fs::path other = write_file(dir.path() / "other.yaml", paper_yaml(5.0) + "formation: [{L: 1.0, psi: -1.5}]\n");
  const fs::path xml = write_dds_config(dir.path(), domain, 6);
  const fs::path out = dir.path() / "run";
  const auto args = [&](const std::string& exe, const fs::path& scenario) {
    return std::vector<std::string>{exe, "--scenario", scenario.string(), "--out", out.string(), "--domain",
                                    std::to_string(domain), "--dds-config", xml.string()};
  };
  // The agents first (each logs its hash once its participant exists), then the plant:
  // every agent is on the domain when the plant announces itself.
  std::vector<size_t> agents;
  for (int i = 1; i <= 2; ++i) {
    auto a = args(kAgent, other);
    a.insert(a.end(), {"--id", std::to_string(i)});
    const fs::path alog = dir.path() / ("agent_" + std::to_string(i) + ".log");
    agents.push_back(sup.spawn("agent_" + std::to_string(i), a, alog));
    for (int k = 0; k < 200 && file_text(alog).find("method hash") == std::string::npos; ++k) {
      std::this_thread::sleep_for(milliseconds(50));
    }
  }
  const size_t plant = sup.spawn("plant", args(kPlant, sc), dir.path() / "plant.log");
  ASSERT_TRUE(sup.wait(plant, milliseconds(40000))) << "the plant did not refuse";
  EXPECT_EQ(sup.child(plant).exit->code, 1);
  const std::string log = file_text(dir.path() / "plant.log");
  const std::string mine = io::hash_hex(io::method_hash(io::load_scenario(sc.string())));
  const std::string theirs = io::hash_hex(io::method_hash(io::load_scenario(other.string())));
  ASSERT_NE(mine, theirs);
  EXPECT_NE(log.find("parsed another scenario"), std::string::npos) << log;
  EXPECT_NE(log.find(mine), std::string::npos) << log;
  EXPECT_NE(log.find(theirs), std::string::npos) << log;
  EXPECT_NE(log.find("refusing to start"), std::string::npos) << log;
  const auto pj = read_json(out / "plant.json");
  std::printf("agents on another scenario: plant exit %d, scenario_mismatches %lld, steps %lld\n",
              sup.child(plant).exit->code, static_cast<long long>(plant_event(pj, "scenario_mismatches")),
              static_cast<long long>(pj["steps"].get<std::int64_t>()));
  EXPECT_GE(plant_event(pj, "scenario_mismatches"), 1) << pj.dump(2);
  EXPECT_EQ(pj["steps"].get<std::int64_t>(), 0);
  EXPECT_LE(rows_so_far(out / "robot_0.csv"), 0u);
  // An agent that read the plant's announcement refuses too (exit 1) and stays until the
  // plant is gone, so the plant read its hash; one that matched nothing before the plant
  // left waits for a plant (stopped here). Neither ever steps.
  int refused = 0;
  for (size_t k = 0; k < agents.size(); ++k) {
    if (!sup.wait(agents[k], milliseconds(15000))) sup.stop(agents[k], milliseconds(3000));
    const auto aj = agent_json(out, static_cast<int>(k) + 1);
    const std::string alog = file_text(dir.path() / ("agent_" + std::to_string(k + 1) + ".log"));
    if (alog.find("refusing to start") != std::string::npos) {
      ++refused;
      EXPECT_EQ(aj["exit_code"].get<int>(), 1) << alog;
      EXPECT_NE(alog.find(mine), std::string::npos) << alog;  // it names the plant's hash
    }
    EXPECT_EQ(aj["steps"].get<std::int64_t>(), 0) << aj.dump(2);
    EXPECT_EQ(rows_so_far(out / ("robot_" + std::to_string(k + 1) + ".csv")), 0u);
  }
  EXPECT_GE(refused, 1);
  std::printf("agents on another scenario: %d of 2 agents refused too\n", refused);
  expect_all_gone(sup);
}

}  // namespace
}  // namespace cefc::it
