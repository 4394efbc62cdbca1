#include "agent_dds/agent.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "agent_dds/dds_transport.hpp"
#include "agent_dds/file_sink.hpp"
#include "agent/lockstep_driver.hpp"
#include "agent/realtime_loop.hpp"
#include "idl/ready.hpp"
#include "io/method_hash.hpp"
#include "runtime/files.hpp"
#include "runtime/json_blocks.hpp"
#include "runtime/log.hpp"
#include "runtime/scheduling.hpp"
#include "runtime/stop_signal.hpp"
#include "runtime/time_grid.hpp"

namespace cefc::agent_dds {

using namespace agent;  // the loops, the samples, the transport interface

namespace {

static_assert(exit_code(RunEnd::kDone) == runtime::kExitOk && exit_code(RunEnd::kTimeout) == runtime::kExitCommandTimeout &&
              exit_code(RunEnd::kPlantSilent) == runtime::kExitError && exit_code(RunEnd::kPeerGone) == runtime::kExitError &&
              exit_code(RunEnd::kSendFailed) == runtime::kExitError);
using Steady = std::chrono::steady_clock;

std::string fmt_ids(const std::vector<int>& ids) {
  std::string s;
  for (const int id : ids) {
    if (!s.empty()) s += ",";
    s += std::to_string(id);
  }
  return s;
}

using dds::guid_text;

// How the wait for readiness ended.
enum class Readiness : std::uint8_t { kReady, kStopped, kRefused };

// Why the plant(s) that announced this robot must not be followed ("": they may): two
// plants for one robot, or a plant that parsed another scenario. Counted in `s`.
std::string plant_refusal(const std::vector<idl::ReadyAnnouncer>& plants, int robot, std::uint64_t method_hash,
                          Summary& s) {
  if (plants.size() > 1) {
    s.foreign_plant_announcements = static_cast<std::int64_t>(plants.size()) - 1;
    std::string who;
    for (const auto& p : plants) who += (who.empty() ? "" : ", ") + guid_text(p.participant);
    return fmt::format("{} plants announced robot {} (participants {}): two plants for one robot", plants.size(),
                       robot, who);
  }
  for (const auto& p : plants) {
    if (p.method_hash == method_hash) continue;
    s.scenario_mismatches = 1;
    return fmt::format("the plant (participant {}) parsed another scenario: its method hash is {}, this agent's {} "
                       "(every process of a run must read the same scenario: io/method_hash.hpp)",
                       guid_text(p.participant), io::hash_hex(p.method_hash), io::hash_hex(method_hash));
  }
  return {};
}

// Whether the pinned plant is among the plants that announced this robot (every
// cefc-plant does at once).
bool plant_announced(const std::vector<idl::ReadyAnnouncer>& plants, const dds::Guid& pinned) {
  return std::any_of(plants.begin(), plants.end(), [&](const idl::ReadyAnnouncer& p) { return p.participant == pinned; });
}

// A refusing agent announces itself (not started) with its method hash and stays until
// the plants it refused are gone (at most kRefusalLinger), so each of them reads the
// hash too and refuses, naming this agent, instead of waiting for it until its timeout.
constexpr auto kRefusalLinger = std::chrono::seconds(10);
void linger_refused(DdsTransport& t, int robot, std::uint64_t method_hash,
                    std::unique_ptr<idl::ReadyAnnouncement>& announcement) {
  announcement = idl::announce_ready(t.participant(), idl::ReadyRole::kAgent, {robot}, method_hash, false);
  const auto until = Steady::now() + kRefusalLinger;
  while (!runtime::stop_requested() && Steady::now() < until && !t.plant_announcers().empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// Waits until DDS matched the neighbours' state writers (exactly), the neighbours'
// readers, the plant's pose writer, command reader and tick writer, and the one plant
// that announced this robot (with this agent's method hash); then announces readiness
// over DDS (idl/ready.hpp; `announcement` keeps it alive) and writes the readiness file
// when --ready-dir is given. kRefused (the reason logged, counted in `s`): a second plant
// for this robot, or a plant on another scenario; kStopped: a signal came first.
Readiness wait_ready(DdsTransport& t, const AgentOptions& opt, std::uint64_t method_hash, spdlog::logger& log,
                     std::vector<int>& ready_ids, double& match_ms,
                     std::unique_ptr<idl::ReadyAnnouncement>& announcement, Summary& s) {
  const auto start = Steady::now();
  auto last_progress = start;
  const int ew = t.expected_state_writers();
  const int er = t.expected_state_readers();
  while (!runtime::stop_requested()) {
    const auto plants = t.plant_announcers();  // polls the readiness watch once per round
    if (const std::string why = plant_refusal(plants, opt.id, method_hash, s); !why.empty()) {
      log.error("{}: refusing to start (no robot has moved)", why);
      linger_refused(t, opt.id, method_hash, announcement);
      return Readiness::kRefused;
    }
    const auto m = t.matches();
    const bool progress = Steady::now() - last_progress >= std::chrono::seconds(5);
    if (progress) last_progress = Steady::now();
    if (m.state_writers > ew && progress) {
      log.error("state reader matched {} writers, expected {}", m.state_writers, ew);
    }
    // The plant's tick and pose writers and the neighbours' state writers are pinned
    // here (the only stop tick obeyed, the only poses and states used).
    if (m.state_writers == ew && m.state_readers >= er && m.pose_writers >= 1 &&
        m.cmd_readers >= 1 && m.tick_writers >= 1 && t.pin_peers() &&
        plant_announced(plants, t.plant_participant())) {
      ready_ids = t.matched_neighbour_ids();
      match_ms = std::chrono::duration<double, std::milli>(Steady::now() - start).count();
      if (!opt.ready_dir.empty()) {
        std::filesystem::create_directories(opt.ready_dir);
        runtime::write_file_atomic(opt.ready_dir / ("agent_" + std::to_string(opt.id)), "ready\n");
      }
      announcement = idl::announce_ready(t.participant(), idl::ReadyRole::kAgent, {opt.id}, method_hash);
      log.info("ready: matched neighbour writers {} (robots {}), plant {}, in {:.0f} ms", m.state_writers,
               fmt_ids(ready_ids), guid_text(t.plant_participant()), match_ms);
      return Readiness::kReady;
    }
    if (progress) {
      log.info("waiting for matches: state writers {}/{}, state readers {}/{}, pose {}, "
               "command {}, tick {}",
               m.state_writers, ew, m.state_readers, er, m.pose_writers, m.cmd_readers,
               m.tick_writers);
    }
    t.wait(std::chrono::milliseconds(5), kAll);
  }
  return Readiness::kStopped;
}

}  // namespace

int run_agent(const core::Scenario& sc, const AgentOptions& opt_in) {
  opt_in.validate(sc);
  AgentOptions opt = opt_in;
  opt.config_xml = opt.config_or_default(sc.n());
  const auto t0 = Steady::now();
  const int i = opt.id;
  auto log = runtime::named_logger("agent." + std::to_string(i));
  const bool rt = opt.mode == runtime::Mode::kRealtime;
  // Before the participant: Cyclone's threads inherit the scheduling policy.
  const runtime::FifoScheduling sched(rt ? sc.realtime.priority : 0);
  if (!sched.error.empty()) log->warn("realtime.priority: {}; running time-shared", sched.error);
  const auto period = runtime::period_from_hz(opt.control_hz);
  DdsTransport transport(i, sc.n(), opt.mode, period, opt.domain, opt.config_xml);
  FileSink sink(opt.out_dir, i, log);
  MonotonicClock clock;
  std::unique_ptr<LockstepDriver> lockstep;
  std::unique_ptr<RealtimeLoop> realtime;
  if (rt) {
    RealtimeOptions ro;
    ro.control_hz = opt.control_hz;
    ro.plant_hz = opt.plant_hz;
    ro.start_timeout = std::chrono::milliseconds(opt.step_timeout_ms);
    if (opt.plant_silence_ms > 0) ro.plant_silence = std::chrono::milliseconds(opt.plant_silence_ms);
    realtime = std::make_unique<RealtimeLoop>(sc, i, transport, clock, sink, ro);
  } else {
    lockstep = std::make_unique<LockstepDriver>(sc, i, transport, sink);
  }

  std::vector<int> ready_ids;
  double match_ms = 0.0;
  std::unique_ptr<idl::ReadyAnnouncement> announcement;
  const std::uint64_t hash = io::method_hash(sc);
  log->info("scenario method hash {}", io::hash_hex(hash));
  Summary refusal;  // what the readiness checks counted
  const Readiness readiness = wait_ready(transport, opt, hash, *log, ready_ids, match_ms, announcement, refusal);
  const bool ready = readiness == Readiness::kReady;
  const auto silence = opt.plant_silence_ms > 0 ? std::chrono::milliseconds(opt.plant_silence_ms)
                                                : LockstepDriver::kDefaultPlantSilence;
  int rc = runtime::kExitError;  // refused: the loop never runs
  if (readiness != Readiness::kRefused) {
    const RunEnd end = rt ? realtime->run(runtime::stop_flag())
                          : lockstep->run(runtime::stop_flag(), std::chrono::milliseconds(opt.step_timeout_ms), silence);
    if (end == RunEnd::kSendFailed) log->error("DDS write failed: {}", transport.last_error());
    rc = exit_code(end);
  }

  Summary s = rt ? realtime->summary() : lockstep->summary();
  s.exit_code = rc;
  s.foreign_plant_announcements = refusal.foreign_plant_announcements;
  s.scenario_mismatches = refusal.scenario_mismatches;
  nlohmann::json& x = sink.extra;
  x["ready"] = ready;
  x["wall_time_s"] = std::chrono::duration<double>(Steady::now() - t0).count();
  x["time_to_match_ms"] = match_ms;
  if (rt) x["scheduling"] = runtime::scheduling_json(sched);
  try {
    x["deadline_misses"] = transport.deadline_misses();
    // At readiness (the claim the tests check) and at exit (writers may be gone).
    x["matched_neighbour_writers"] = {{"count", ready_ids.size()}, {"robots", ready_ids}};
    const auto ids = transport.matched_neighbour_ids();
    x["matched_neighbour_writers_at_exit"] = {{"count", ids.size()}, {"robots", ids}};
    x["expected_neighbour_writers"] = transport.expected_state_writers();
  } catch (const std::exception& e) {
    x["dds_error"] = e.what();
  }
  sink.on_summary(s);
  log->info("exit {} after {} steps, {} rows", rc, s.steps, sink.rows());
  return rc;
}

void AgentOptions::validate(const core::Scenario& sc) const {
  if (id < 1 || id > sc.n()) {
    throw std::invalid_argument("--id = " + std::to_string(id) + " (must be in [1, " +
                                std::to_string(sc.n()) + "], the scenario's followers)");
  }
  if (plant_silence_ms < 0) {
    throw std::invalid_argument("--plant-silence-ms = " + std::to_string(plant_silence_ms) +
                                " (must be >= 0; 0 = the mode's default)");
  }
  validate_common();
}


}  // namespace cefc::agent_dds
