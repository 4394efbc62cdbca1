#include "tools/run/launch.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "io/scenario_io.hpp"
#include "runtime/files.hpp"
#include "runtime/stop_signal.hpp"
#include "tools/run/merge.hpp"
#include "tools/run/packet_net.hpp"

namespace cefc::tools::run {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// Counts the rows of a growing CSV incrementally (newlines after the header).
class RowCounter {
 public:
  explicit RowCounter(fs::path file) : file_(std::move(file)) {}
  std::int64_t rows() {
    std::FILE* f = std::fopen(file_.c_str(), "rb");
    if (f == nullptr) return 0;
    if (std::fseek(f, offset_, SEEK_SET) == 0) {
      char buf[65536];
      size_t got = 0;
      while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) {
        lines_ += std::count(buf, buf + got, '\n');
        offset_ += static_cast<long>(got);
      }
    }
    std::fclose(f);
    return lines_ > 0 ? lines_ - 1 : 0;
  }

 private:
  fs::path file_;
  long offset_ = 0;
  std::int64_t lines_ = 0;
};

ProcessRecord record_of(const runtime::Child& ch, const fs::path& out) {
  const runtime::ChildExit ex = ch.exit.value_or(runtime::ChildExit{});
  ProcessRecord p;
  p.name = ch.name;
  p.pid = ch.pid;
  p.exit = ex.describe();
  p.exit_code = ex.code;
  p.signal = ex.signal;
  p.stopped_by_run = ch.signalled_by_us;
  p.log = ch.log.lexically_relative(out).string();
  for (const auto& x : ch.earlier) p.earlier.push_back(x.describe());
  return p;
}

void fail_once(LaunchOutcome& st, const std::string& error) {
  if (st.failed || st.interrupted) return;
  st.failed = true;
  st.error = error;
}

// The router after the children (SIGTERM: it writes its counters and removes the
// namespaces), then `cefc-netem down` for whatever a crashed router left.
void stop_router(runtime::ProcessSupervisor& net_sup, PacketNet& pnet, const RunPlan& p, LaunchOutcome& st) {
  if (net_sup.child(0).running()) net_sup.stop(0, std::chrono::milliseconds(10000));
  pnet.down();
  const runtime::ChildExit rx = net_sup.child(0).exit.value_or(runtime::ChildExit{});
  if (!rx.ok()) {
    fail_once(st, "cefc-netem did not exit cleanly (" + rx.describe() + "; see " + (p.logs / "router.log").string() +
                      ")");
  }
}

LaunchRecord record_launch(const RunPlan& p, const LaunchSettings& s, const PacketNet& pnet, LaunchOutcome st,
                           const Launcher& launcher, const runtime::ProcessSupervisor& net_sup,
                           const fs::path& final_out) {
  LaunchRecord r;
  r.mode = runtime::to_string(p.mode);
  r.net = p.packet ? "packet" : "sample";
  r.supervise = to_string(s.supervision);
  r.domain = p.domain;
  r.dds_config = p.dds_config_name();
  r.secure = s.secure_text.empty() ? json(false) : json(s.secure_text);
  for (const runtime::Child& ch : launcher.children().children()) {
    // Stopped at our request: a clean exit (0) is expected; a SIGKILL after the grace
    // period means it did not stop by itself.
    if (ch.exit && !ch.exit->ok()) {
      fail_once(st, ch.name + " did not exit cleanly (" + ch.exit->describe() + "; see " + ch.log.string() + ")");
    }
    r.processes.push_back(record_of(ch, p.out));
  }
  for (const auto& ch : net_sup.children()) r.processes.push_back(record_of(ch, p.out));
  if (p.packet) r.packet = {{"run", pnet.run}, {"netns", pnet.netns}, {"addresses", pnet.address}};
  // Paths in the error name where the files will be once committed.
  for (size_t at = 0; (at = st.error.find(p.out.string(), at)) != std::string::npos;) {
    st.error.replace(at, p.out.string().size(), final_out.string());
    at += final_out.string().size();
  }
  r.ready_s = st.ready_s;
  r.run_s = st.run_s;
  r.interrupted = st.interrupted;
  r.failed = st.failed;
  r.error = st.error;
  r.wall_time_s = seconds_since(s.t0);
  return r;
}

}  // namespace

LaunchRecord launch_run(const RunPlan& p, const core::Scenario& sc, const LaunchSettings& s, PacketNet& pnet,
                        const fs::path& final_out) {
  // Destroyed in reverse order: the children first (launcher), then the router
  // (net_sup), whatever way this function is left; the caller's pnet downs last.
  runtime::ProcessSupervisor net_sup;
  if (p.packet) pnet.start(sc, p.out, net_sup);
  LaunchOptions lo;
  lo.start_timeout_s = s.start_timeout_s;
  lo.timeout_s = s.timeout_s;
  lo.stop_grace_s = s.stop_grace_s;
  lo.progress = s.progress;
  lo.total_s = p.total_s;
  lo.t0 = s.t0;
  lo.supervision = s.supervision;
  lo.max_restarts = s.max_restarts;
  Launcher launcher(lo);
  for (const ProcessPlan& c : p.processes) launcher.spawn(c.name, c.argv, c.log, c.restartable);
  launcher.spawn_ready_waiter(p.ready_waiter.argv, p.ready_waiter.log);
  if (p.packet) launcher.watch(net_sup, "cefc-netem (the packet router)", p.logs / "router.log");
  launcher.write_pids(p.logs / "pids.txt");

  // The progress bar's simulated time: the plant's recorded rows of robot 0 (on the
  // control grid in both modes), from t = 0; without rows, the wall time since ready.
  RowCounter plant_rows(p.out / "robot_0.csv");
  const bool rows = sc.record_every > 0;
  LaunchOutcome st = launcher.run([&](double wall_s) {
    return rows ? static_cast<double>(plant_rows.rows()) * p.record_period_s : wall_s;
  });
  launcher.stop();
  if (p.packet) stop_router(net_sup, pnet, p, st);
  if (runtime::stop_requested()) st.interrupted = true;
  LaunchRecord r = record_launch(p, s, pnet, st, launcher, net_sup, final_out);
  r.scenario_yaml = io::scenario_to_yaml(sc);
  runtime::write_file_atomic(p.out / "launch.json", to_json(r).dump(2) + "\n");
  return r;
}

}  // namespace cefc::tools::run
