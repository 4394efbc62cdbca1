#include "tools/run/plan.hpp"

#include <algorithm>
#include <fstream>
#include <stdexcept>

#include "io/scenario_io.hpp"
#include "tools/run/launcher.hpp"
#include "tools/secure_run.hpp"

namespace cefc::tools::run {

namespace fs = std::filesystem;

namespace {

std::string enclave_of(const RunPlan& p, int robot) {
  return p.secure ? SecureRun::enclave_of_robot(robot) : std::string();
}

// Robot r's config: DIR/dds.xml, or its own (DIR/dds/r<r>.xml in packet mode,
// DIR/dds/<enclave>.xml when secure) with its namespace's address and peers.
ConfigFile config_of(const RunPlan& p, const PlanInputs& in, int r) {
  ConfigFile c{p.out / "dds.xml", p.base_config, enclave_of(p, r)};
  if (p.packet) {
    const PacketLayout& l = *in.layout;
    c.options.interface_address = l.address.at(static_cast<size_t>(r));
    c.options.allow_multicast = false;
    c.options.peers = l.address;
    c.options.participants = 2;  // one process per namespace (robot 0's: the plant and cefc wait-ready)
  }
  if (p.secure) {
    c.path = p.out / "dds" / (c.enclave + ".xml");
  } else if (p.packet) {
    std::string file = "r";  // (not "r" + to_string: GCC 12 -Wrestrict false positive)
    file += std::to_string(r);
    c.path = p.out / "dds" / (file + ".xml");
  }
  return c;
}

ProcessPlan child(const RunPlan& p, const PlanInputs& in, int robot, const fs::path& exe) {
  ProcessPlan c;
  c.robot = robot;
  c.name = robot == 0 ? "plant" : "agent_" + std::to_string(robot);
  c.log = p.logs / (c.name + ".log");
  c.enclave = enclave_of(p, robot);
  c.dds_config = config_of(p, in, robot).path;
  if (p.packet) {
    c.netns = in.layout->netns.at(static_cast<size_t>(robot));
    c.argv = {in.ip_exe.string(), "netns", "exec", c.netns};
  }
  c.argv.insert(c.argv.end(), {exe.string(), "--scenario", p.scenario_file.string(), "--out", p.out.string(),
                               "--mode", runtime::to_string(p.mode), "--domain", std::to_string(p.domain),
                               "--dds-config", c.dds_config.string()});
  return c;
}

}  // namespace

RunPlan plan_run(const RunOptions& o, const core::Scenario& sc, const PlanInputs& in) {
  RunPlan p;
  p.mode = runtime::mode_from_string(o.mode_name);
  p.packet = o.net == "packet";
  p.secure = o.secure;
  p.n = sc.n();
  p.domain = in.domain;
  p.out = in.out;
  p.logs = in.out / "logs";
  p.scenario_file = in.out / "scenario.yaml";
  p.child_scenario = sc;
  if (p.packet) p.child_scenario.network = core::NetworkSection{};
  if (p.packet && (!in.layout || in.layout->address.size() != static_cast<size_t>(p.n) + 1 ||
                   in.layout->netns.size() != static_cast<size_t>(p.n) + 1)) {
    throw std::invalid_argument("--net packet: the router's layout must name " + std::to_string(p.n + 1) +
                                " namespaces and addresses");
  }
  p.base_config.domain_id = in.domain;
  p.base_config.participants = std::min(p.n + 2, dds::kMaxParticipantIndex);  // plant + n agents + the waiter
  const bool realtime = p.mode == runtime::Mode::kRealtime;
  p.control_period_s = realtime ? 1.0 / sc.realtime.control_hz : sc.dt;
  p.record_period_s = p.control_period_s * std::max(sc.record_every, 1);
  p.total_s = static_cast<double>(sc.steps()) * sc.dt;

  p.configs.push_back({p.out / "dds.xml", p.base_config, ""});
  for (int r = 0; r <= p.n; ++r) {
    ConfigFile c = config_of(p, in, r);
    if (c.path != p.configs.front().path) p.configs.push_back(std::move(c));
  }
  p.processes.push_back(child(p, in, 0, in.plant_exe));
  p.processes.back().argv.insert(p.processes.back().argv.end(),
                                 {"--robots", "all", "--start-timeout-ms",
                                  std::to_string(static_cast<long>(o.start_timeout_s * 1000.0) + 5000)});
  for (int i = 1; i <= p.n; ++i) {
    p.processes.push_back(child(p, in, i, in.agent_exe));
    p.processes.back().argv.insert(p.processes.back().argv.end(), {"--id", std::to_string(i)});
    p.processes.back().restartable = true;
  }
  // Readiness over DDS: `cefc wait-ready` where the plant is (robot 0's namespace), as
  // the supervisor's enclave when secure.
  ProcessPlan& w = p.ready_waiter;
  w.name = "wait_ready";
  w.log = p.logs / "wait_ready.log";
  w.netns = p.processes.front().netns;
  w.dds_config = p.processes.front().dds_config;
  if (p.secure) {
    ConfigFile c = config_of(p, in, 0);
    c.enclave = "supervisor";
    c.path = p.out / "dds" / "supervisor.xml";
    w.enclave = c.enclave;
    w.dds_config = c.path;
    p.configs.push_back(std::move(c));
  }
  if (p.packet) w.argv = {in.ip_exe.string(), "netns", "exec", w.netns};
  w.argv.insert(w.argv.end(), {in.self_exe.string(), "wait-ready", "--domain", std::to_string(p.domain), "--robots",
                               std::to_string(p.n), "--dds-config", w.dds_config.string(), "--timeout",
                               fmt(o.start_timeout_s, 6)});
  return p;
}

void write_plan_files(const RunPlan& p, const SecureRun* secure) {
  std::error_code ec;
  fs::create_directories(p.logs, ec);
  if (ec) throw std::runtime_error("cannot create " + p.logs.string() + ": " + ec.message());
  {
    std::ofstream f(p.scenario_file);
    f << io::scenario_to_yaml(p.child_scenario);
    if (!f) throw std::runtime_error("cannot write " + p.scenario_file.string());
  }
  for (const ConfigFile& c : p.configs) {
    fs::create_directories(c.path.parent_path(), ec);
    if (c.enclave.empty()) {
      dds::write_config_file(c.path.string(), c.options);
      continue;
    }
    if (secure == nullptr) throw std::logic_error("write_plan_files: a secure plan without its keystore");
    secure->write_config(c.options, c.enclave, c.path.parent_path());
  }
}

}  // namespace cefc::tools::run
