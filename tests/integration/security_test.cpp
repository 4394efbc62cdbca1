// DDS Security end to end (docs/security.md), real processes on loopback:
// - a participant without a certificate (security_probe hostile, started before the run,
//   reading every topic and writing forged states, poses, commands and stop ticks) gets
//   0 samples from and 0 matches with a `cefc run --secure` lockstep run, whose
//   trajectory stays byte-identical to `cefc sim`; the same probe does receive from, and
//   does break, a plain run (so the probe can see what security hides);
// - robot 3's valid identity cannot create a state or command writer in robot/1, a pose
//   reader there, or a tick writer (DDS_RETCODE_NOT_ALLOWED_BY_SECURITY at creation), but can in
//   robot/3;
// - permissions with a window in the past refuse the participant; `cefc keys robot`
//   re-issues them and the same participant is accepted;
// - a process with robot 3's valid identity that publishes RobotState claiming robot 1
//   in its own partition robot/3 (cefc_hostile_peer --robot 3 --claim 1), mid-run, has
//   no effect: robot 2 drops every such sample (events.foreign_partition_samples), the
//   trajectory equals `cefc sim`, the run ends with the attack exit code 5.
// Domains 90 (endpoint probes), 99 (secure run), 100 (plain run), 101 (claimed robot). No process outlives a
// test: every one is a child of a runtime::ProcessSupervisor the test owns.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dds/dds.hpp"
#include "keystore_support.hpp"
#include "run_test_support.hpp"
#include "safety_support.hpp"

namespace cefc::it {
namespace {

using std::chrono::milliseconds;
const std::string kProbe = CEFC_IT_SECURITY_PROBE;

// The hostile probe's closing JSON line from its log.
nlohmann::json probe_report(const fs::path& log) {
  const std::string text = file_text(log);
  const auto at = text.rfind("{\"received\"");
  if (at == std::string::npos) {
    ADD_FAILURE() << "no report in " << log << ":\n" << text;
    return nlohmann::json::object();
  }
  return nlohmann::json::parse(text.substr(at, text.find('\n', at) - at));
}

struct RunResult {
  runtime::ChildExit exit;
  nlohmann::json probe;
};

// Starts the hostile probe (plain config on `domain`), lets it settle, runs `cefc run`
// with `extra` args, then stops the probe and returns both.
RunResult run_beside_probe(runtime::ProcessSupervisor& sup, const fs::path& dir, const fs::path& scenario,
                           int domain, const std::vector<std::string>& extra, bool listen_only) {
  const fs::path probe_xml = write_dds_config(dir, domain, 8);
  std::vector<std::string> pargv{kProbe, "hostile", "--domain", std::to_string(domain), "--config",
                                 probe_xml.string(), "--robots", "3", "--seconds", "90"};
  if (listen_only) pargv.push_back("--listen-only");
  const size_t probe = sup.spawn("probe", pargv, dir / "probe.log");
  std::this_thread::sleep_for(milliseconds(500));
  std::vector<std::string> argv{kCefc, "run", scenario.string(), "--out", (dir / "run").string(),
                                "--domain", std::to_string(domain), "--no-figures", "--quiet",
                                "--timeout", "60", "--start-timeout", "20"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  RunResult r;
  r.exit = run_to_end(sup, "run", argv, dir / "run.log", milliseconds(90000));
  EXPECT_TRUE(sup.child(probe).running()) << "the probe ended early:\n" << file_text(dir / "probe.log");
  sup.stop(probe, milliseconds(3000));  // SIGTERM: it prints its report and exits 0
  EXPECT_TRUE(sup.child(probe).exit && sup.child(probe).exit->ok()) << file_text(dir / "probe.log");
  r.probe = probe_report(dir / "probe.log");
  return r;
}

TEST(SecureRun, LockstepEqualsSimAndAHostileParticipantGetsNothingAndChangesNothing) {
  TempDir dir("secure_run");
  runtime::ProcessSupervisor sup;
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(3, 4.0));
  const fs::path ks = make_keystore(sup, dir.path());
  run_sim_reference(sup, dir.path(), sc);

  const RunResult r = run_beside_probe(sup, dir.path(), sc, 99, {"--secure", ks.string()}, false);
  ASSERT_TRUE(r.exit.ok()) << r.exit.describe() << "\n" << file_text(dir.path() / "run.log");
  EXPECT_EQ(r.probe.value("received", -1), 0) << r.probe.dump();
  EXPECT_EQ(r.probe.value("matched_readers", -1), 0) << r.probe.dump();
  EXPECT_EQ(r.probe.value("matched_writers", -1), 0) << r.probe.dump();
  EXPECT_GT(r.probe.value("written", 0), 1000) << r.probe.dump();  // it did try, every 5 ms
  // Bit for bit: the forged samples had no effect, and security none on the arithmetic.
  const std::string a = file_text(dir.path() / "sim" / "trajectory.csv");
  EXPECT_GT(a.size(), 10000u);
  EXPECT_EQ(a, file_text(dir.path() / "run" / "trajectory.csv"));
  const auto s = read_json(dir.path() / "run" / "summary.json");
  EXPECT_EQ(s["extra"]["distributed"]["secure"], ks.string());
  for (const char* name : {"plant", "robot_1", "robot_2", "robot_3", "supervisor"}) {
    EXPECT_NE(file_text(dir.path() / "run" / "dds" / (std::string(name) + ".xml")).find("<Permissions>file:"),
              std::string::npos)
        << name;
  }
  expect_nothing_left(dir.path() / "run", sup);
}

// The control: without --secure the same probe receives the run's samples, and its
// forged stop ticks end the run or change it.
TEST(SecureRun, WithoutSecurityTheProbeSeesAndBreaksTheRun) {
  TempDir dir("plain_run");
  runtime::ProcessSupervisor sup;
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(3, 4.0));
  {
    const RunResult r = run_beside_probe(sup, dir.path(), sc, 100, {}, true);
    ASSERT_TRUE(r.exit.ok()) << file_text(dir.path() / "run.log");
    EXPECT_GT(r.probe.value("received", 0), 100) << r.probe.dump();
    EXPECT_GT(r.probe.value("matched_readers", 0), 0) << r.probe.dump();
  }
  run_sim_reference(sup, dir.path(), sc);
  const RunResult w = run_beside_probe(sup, dir.path(), sc, 100, {}, false);
  EXPECT_GT(w.probe.value("matched_writers", 0), 0) << w.probe.dump();
  const bool broken = !w.exit.ok() || file_text(dir.path() / "sim" / "trajectory.csv") !=
                                          file_text(dir.path() / "run" / "trajectory.csv");
  EXPECT_TRUE(broken) << "a plain run ignored forged stop ticks and commands";
  expect_all_gone(sup);
}

// `--secure` without a value: a fresh temporary keystore, removed when the run ends.
TEST(SecureRun, TemporaryKeystoreRunsAndIsRemoved) {
  TempDir dir("secure_tmp");
  runtime::ProcessSupervisor sup;
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(3, 1.0));
  const fs::path out = dir.path() / "run";
  const auto ex = run_to_end(sup, "run", {kCefc, "run", sc.string(), "--out", out.string(), "--domain", "100",
                                          "--no-figures", "--quiet", "--timeout", "60", "--secure"},
                             dir.path() / "run.log", milliseconds(90000));
  ASSERT_TRUE(ex.ok()) << file_text(dir.path() / "run.log");
  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["extra"]["distributed"]["secure"], "temporary keystore");
  EXPECT_EQ(s["steps"], 100);
  const std::string xml = file_text(out / "dds" / "robot_2.xml");
  const auto at = xml.find("<IdentityCA>file:");
  ASSERT_NE(at, std::string::npos) << xml;
  const fs::path ca = xml.substr(at + 17, xml.find('<', at + 17) - at - 17);
  EXPECT_EQ(ca.filename(), "identity_ca.cert.pem");
  EXPECT_FALSE(fs::exists(ca.parent_path().parent_path().parent_path())) << "temporary keystore left behind";
  expect_nothing_left(out, sup);
}

// security_probe endpoint with enclave `name`'s config on domain 90: (exit, output).
std::pair<int, std::string> probe_endpoint(runtime::ProcessSupervisor& sup, const fs::path& dir,
                                           const fs::path& ks, const std::string& name, const std::string& kind,
                                           const std::string& topic, const std::string& partition) {
  const fs::path xml = enclave_config(sup, dir, ks, name, 90, 4);
  const fs::path log = dir / ("probe_" + name + "_" + kind + "_" + topic + ".log");
  const auto ex = run_to_end(sup, "probe", {kProbe, "endpoint", "--domain", "90", "--config", xml.string(),
                                            "--kind", kind, "--topic", topic, "--partition", partition},
                             log, milliseconds(20000));
  return {ex.code, file_text(log)};
}

TEST(AccessControl, RobotThreesIdentityIsRefusedInRobotOnesPartition) {
  TempDir dir("access");
  runtime::ProcessSupervisor sup;
  const fs::path ks = make_keystore(sup, dir.path());
  struct Case {
    std::string kind, topic, partition;
    bool allowed;
  };
  const std::vector<Case> cases = {
      {"writer", "state", "robot/1", false}, {"writer", "cmd", "robot/1", false},
      {"reader", "pose", "robot/1", false},  {"writer", "tick", "", false},
      {"writer", "pose", "robot/3", false},  {"reader", "state", "robot/1", false},
      {"writer", "state", "robot/3", true},  {"writer", "cmd", "robot/3", true},
      {"reader", "state", "robot/2", true},  {"reader", "pose", "robot/3", true},
  };
  for (const Case& c : cases) {
    const auto [code, out] = probe_endpoint(sup, dir.path(), ks, "robot_3", c.kind, c.topic, c.partition);
    const std::string what = c.kind + " " + c.topic + " in \"" + c.partition + "\": " + out;
    if (c.allowed) {
      EXPECT_EQ(code, 0) << what;
      EXPECT_NE(out.find("endpoint: ok"), std::string::npos) << what;
    } else {
      EXPECT_EQ(code, 3) << what;
      // dds_strretcode(DDS_RETCODE_NOT_ALLOWED_BY_SECURITY), and the code.
      EXPECT_NE(out.find("Not Allowed By Security (" + std::to_string(dds::kRetNotAllowedBySecurity) + ")"),
                std::string::npos)
          << what;
    }
  }
  // The plant may publish robot 1's pose; the supervisor may not publish anything.
  EXPECT_EQ(probe_endpoint(sup, dir.path(), ks, "plant", "writer", "pose", "robot/1").first, 0);
  EXPECT_EQ(probe_endpoint(sup, dir.path(), ks, "supervisor", "writer", "tick", "").first, 3);
  expect_all_gone(sup);
}

TEST(AccessControl, ExpiredPermissionsAreRefusedAndTheReissueIsAccepted) {
  TempDir dir("expiry");
  runtime::ProcessSupervisor sup;
  const fs::path ks = make_keystore(sup, dir.path());
  auto keys = [&](const std::vector<std::string>& args) {
    std::vector<std::string> argv{kCefc, "keys"};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_to_end(sup, "keys", argv, dir.path() / "keys.log", milliseconds(20000));
  };
  ASSERT_TRUE(keys({"robot", ks.string(), "1", "--permissions-only", "--not-before", "2020-01-01T00:00:00Z",
                    "--not-after", "2020-01-02T00:00:00Z"})
                  .ok())
      << file_text(dir.path() / "keys.log");
  EXPECT_EQ(keys({"check", ks.string(), "robot_1"}).code, 1);
  EXPECT_NE(file_text(dir.path() / "keys.log").find("expired at 2020-01-02T00:00:00Z"), std::string::npos);
  const auto [code, out] = probe_endpoint(sup, dir.path(), ks, "robot_1", "writer", "state", "robot/1");
  EXPECT_EQ(code, 4) << out;  // the participant itself is refused
  EXPECT_NE(out.find("participant: "), std::string::npos) << out;

  ASSERT_TRUE(keys({"robot", ks.string(), "1", "--permissions-only", "--days", "1"}).ok());
  EXPECT_EQ(keys({"check", ks.string(), "robot_1"}).code, 0) << file_text(dir.path() / "keys.log");
  const auto [code2, out2] = probe_endpoint(sup, dir.path(), ks, "robot_1", "writer", "state", "robot/1");
  EXPECT_EQ(code2, 0) << out2;
  // A run refuses to start with an expired enclave, naming it and the command to fix it.
  ASSERT_TRUE(keys({"robot", ks.string(), "2", "--permissions-only", "--not-before", "2020-01-01T00:00:00Z",
                    "--not-after", "2020-01-02T00:00:00Z"})
                  .ok());
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(3, 1.0));
  const auto run = run_to_end(sup, "run", {kCefc, "run", sc.string(), "--out", (dir.path() / "run").string(),
                                           "--domain", "90", "--secure", ks.string(), "--no-figures", "--quiet"},
                              dir.path() / "run.log", milliseconds(30000));
  EXPECT_EQ(run.code, 1);
  const std::string log = file_text(dir.path() / "run.log");
  EXPECT_NE(log.find("enclave robot_2"), std::string::npos) << log;
  EXPECT_NE(log.find("cefc keys robot 2"), std::string::npos) << log;
  expect_all_gone(sup);
}

TEST(AccessControl, RobotThreesIdentityClaimingRobotOneInItsOwnPartitionHasNoEffect) {
  TempDir dir("claim");
  runtime::ProcessSupervisor sup;
  const int domain = 101;
  const fs::path ks = make_keystore(sup, dir.path());
  const fs::path sc = write_file(dir.path() / "chain.yaml", near_chain_yaml(3, 200.0));  // ~10 s: outlasts the hostile
  const fs::path out = dir.path() / "run";
  run_sim_reference(sup, dir.path(), sc);
  // The hostile's config: robot 3's enclave, valid (it may write states in robot/3).
  const fs::path xml = enclave_config(sup, dir.path(), ks, "robot_3", domain);
  const size_t run = start_run(sup, dir.path(), sc, out, domain, "lockstep", {"--secure", ks.string()});
  wait_rows(out / "robot_2.csv", 300);
  const fs::path hlog = dir.path() / "hostile.log";
  const auto ex = run_to_end(sup, "hostile",
                             {kHostile, "--domain", std::to_string(domain), "--dds-config", xml.string(), "--mode",
                              "lockstep", "--kind", "state", "--robot", "3", "--claim", "1", "--x", "100", "--y",
                              "100", "--count", "300", "--period-us", "3000"},
                             hlog, milliseconds(30000));
  ASSERT_TRUE(ex.ok()) << ex.describe() << " " << file_text(hlog);
  // Allowed in robot/3, where robot 2's state reader is the only one (the plant reads none).
  EXPECT_NE(file_text(hlog).find("matched 1"), std::string::npos) << file_text(hlog);
  ASSERT_TRUE(sup.wait(run, milliseconds(120000))) << "cefc run did not finish";
  EXPECT_EQ(sup.child(run).exit->code, 5) << file_text(dir.path() / "run.log");
  const auto a2 = agent_json(out, 2);
  const auto& ev = a2["events"];
  std::printf("robot 3 claiming robot 1 in robot/3: agent 2 foreign_partition_samples %lld (of 300 sent)\n",
              static_cast<long long>(ev.value("foreign_partition_samples", -1)));
  // Reliable, but the reader keeps the last 16 per instance: on a loaded host a few of
  // the 300 may be overwritten before the agent takes them (never used either way).
  const std::int64_t dropped = ev.value("foreign_partition_samples", std::int64_t{-1});
  EXPECT_GE(dropped, 250) << a2.dump(2);
  EXPECT_LE(dropped, 300) << a2.dump(2);
  EXPECT_EQ(ev.value("foreign_writer_samples", -1), 0) << a2.dump(2);       // dropped before pinning
  EXPECT_EQ(ev.value("writer_restarts", -1), 0) << a2.dump(2);
  EXPECT_EQ(file_text(dir.path() / "sim" / "trajectory.csv"), file_text(out / "trajectory.csv"));
  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["events"]["totals"]["by_kind"].value("foreign_partition_samples", std::int64_t{-1}), dropped)
      << s["events"].dump(2);
  expect_nothing_left(out, sup);
}

}  // namespace
}  // namespace cefc::it
