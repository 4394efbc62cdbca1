#include "tools/run/collect.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "io/network_summary.hpp"
#include "io/run_events.hpp"
#include "tools/run/process_counters.hpp"

namespace cefc::tools::run {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

void fail_once(CollectedRun& c, const std::string& error) {
  if (c.failed || c.interrupted) return;
  c.failed = true;
  c.error = error;
}

// The mode: the launcher's, else the plant's counters', else agent 1's.
std::string mode_of(const CollectedRun& c, const std::optional<json>& plant, const Records& records) {
  if (c.launch) return c.launch->mode;
  std::vector<std::string> ignored;
  for (const auto& j : {plant, records.json("agent_1.json", ignored)}) {
    if (j && j->is_object() && j->contains("mode") && (*j)["mode"].is_string()) return (*j)["mode"].get<std::string>();
  }
  return "lockstep";
}

// What one process (plant or agent) reports: its launch record (if any), its counters,
// its events (with its earlier incarnations').
struct ProcessCounters {
  std::vector<json> agents;  ///< agent_<i>.json by robot 1..n (null when missing)
  std::map<std::string, io::EventCounts> events;
  std::int64_t law_nonfinite = 0;
  std::int64_t plant_steps = -1;
  json processes = json::array();
};

json launch_process_json(const ProcessRecord& p) {
  json j = {{"name", p.name},           {"pid", p.pid},       {"exit", p.exit},
            {"exit_code", p.exit_code}, {"signal", p.signal}, {"stopped_by_run", p.stopped_by_run},
            {"log", p.log}};
  return j;
}

// Earlier incarnations: their counters (when they lived to write them) and the restarts
// themselves (a fault): the launcher's count, else the incarnation files found.
void add_earlier(const Records& records, const std::string& name, const ProcessRecord* launched,
                 ProcessCounters& pc, json& p) {
  std::int64_t restarts = 0;
  for (int k = 1;; ++k) {
    const std::string file = incarnation_file(name + ".json", k);
    const bool csv = records.find(incarnation_file("robot_" + name.substr(name.find('_') + 1) + ".csv", k)).has_value();
    std::vector<std::string> ignored;  // a killed incarnation may leave a torn file
    const auto e = records.json(file, ignored);
    if (!e && !csv && !records.find(file)) break;
    restarts = k;
    if (e) {
      for (const auto& [kind, count] : process_events(*e, false)) pc.events[name][kind] += count;
    }
  }
  if (launched != nullptr) restarts = static_cast<std::int64_t>(launched->earlier.size());
  if (restarts == 0) return;
  pc.events[name][io::event_key(io::EventKind::kAgentRestarts)] = restarts;
  if (launched != nullptr) p["earlier_incarnations"] = launched->earlier;
}

void add_process(CollectedRun& c, const Records& records, const std::string& name, ProcessCounters& pc) {
  const bool is_plant = name == "plant";
  const ProcessRecord* launched = nullptr;
  if (c.launch) {
    for (const auto& p : c.launch->processes) launched = p.name == name ? &p : launched;
  }
  json p = launched != nullptr ? launch_process_json(*launched) : json{{"name", name}};
  const auto j = records.json(name + ".json", c.problems);
  if (!j && !records.find(name + ".json")) c.problems.push_back(name + ".json missing");
  p["counters"] = j ? *j : json(nullptr);
  if (j) pc.events[name] = process_events(*j, is_plant);
  if (!is_plant) {
    add_earlier(records, name, launched, pc, p);
    pc.agents.push_back(j ? *j : json(nullptr));
    if (pc.events.count(name) > 0) pc.law_nonfinite += pc.events[name]["law_nonfinite"];
  }
  if (j && j->is_object()) {
    if (is_plant) {
      for (const char* key : {"steps", "steps_completed", "ticks"}) {
        if (j->contains(key) && (*j)[key].is_number_integer()) {
          pc.plant_steps = (*j)[key].get<std::int64_t>();
          break;
        }
      }
    }
    // Without the launcher's record, the process's own exit code is all there is.
    const json code = j->value("exit_code", json(nullptr));
    if (launched == nullptr && code.is_number_integer() && code.get<int>() != 0) {
      fail_once(c, name + " exited " + code.dump() + " (" + name + ".json exit_code; see its log)");
    }
  }
  pc.processes.push_back(std::move(p));
}

// summary.json "network": the router's per-link counters (packet level), or the union
// of the agents' links (the sample-level model in their receive paths: exactly the
// simulator's set of links, same layout as `cefc sim`'s); null without a network.
json network_of(const CollectedRun& c, bool packet, const Records& records, const ProcessCounters& pc) {
  const core::Scenario& sc = c.scenario;
  if (packet) {
    std::vector<std::string> ignored;
    const auto router = records.json("router.json", ignored);
    json net = io::network_summary(sc, router ? router_link_counters(*router)
                                              : std::map<std::string, netem::LinkCounters>{});
    net["level"] = "packet";
    const json layout = c.launch ? c.launch->packet : json(nullptr);
    for (const char* k : {"run", "netns"}) net[k] = layout.is_object() ? layout.value(k, json(nullptr)) : json(nullptr);
    net["addresses"] = layout.is_object() ? layout.value("addresses", json(nullptr)) : json(nullptr);
    net["plant_links_unimpaired"] = "0->i (i >= 2) and i->0: the plant's poses and commands";
    net["router"] = router ? *router : json(nullptr);
    return net;
  }
  if (sc.network.empty()) return nullptr;
  return io::network_summary(sc, agent_link_counters(pc.agents));
}

json distributed_json(const CollectedRun& c, bool packet, bool true_errors, double dt_rec, double steps_run,
                      const json& processes) {
  const LaunchRecord* l = c.launch ? &*c.launch : nullptr;
  const double run_s = l != nullptr ? l->run_s : 0.0;
  json d = {{"mode", c.mode},
            {"net", packet ? "packet" : "sample"},
            {"domain", l != nullptr ? json(l->domain) : json(nullptr)},
            {"dds_config", l != nullptr ? json(l->dds_config) : json(nullptr)},
            {"secure", l != nullptr ? l->secure : json(nullptr)},
            {"processes", processes},
            {"readiness", l != nullptr ? json("dds") : json(nullptr)},
            {"supervise", l != nullptr ? json(l->supervise) : json(nullptr)},
            {"start_to_ready_s", l != nullptr && l->ready_s >= 0 ? json(l->ready_s) : json(nullptr)},
            {"run_s", l != nullptr ? json(run_s) : json(nullptr)},
            {"steps_per_s", run_s > 0 ? json(steps_run / run_s) : json(l != nullptr ? json(0.0) : json(nullptr))},
            {"rows", c.merged.rows.size()},
            // The metrics are computed from the merged rows, on this grid (the recorded steps).
            {"metrics_dt_s", dt_rec},
            // e recomputed from the rows' positions (true errors); V, q, E are the robots' own.
            {"metrics_true_errors", true_errors},
            {"problems", c.problems},
            {"error", c.error.empty() ? json(nullptr) : json(c.error)}};
  if (c.mode == "realtime") {
    d["periods"] = {{"held_rows", c.merged.held}, {"superseded_rows", c.merged.superseded},
                    {"dropped_rows", c.merged.dropped}};
  }
  return d;
}

}  // namespace

std::optional<LaunchRecord> launch_record_of(const Records& records) {
  const auto file = records.find("launch.json");
  if (!file) return std::nullopt;
  const auto j = read_json(*file);
  if (!j) throw std::invalid_argument(file->string() + ": not valid JSON (a launch record of cefc run)");
  return launch_record_from_json(*j, file->string());
}

CollectedRun collect_run(const core::Scenario& sc, const Records& records) {
  CollectedRun c;
  c.scenario = sc;
  c.launch = launch_record_of(records);
  const int n = sc.n();
  std::vector<std::string> named_below;  // add_process names a bad plant.json
  const auto plant = records.json("plant.json", named_below);
  c.mode = mode_of(c, plant, records);
  const bool realtime = c.mode == "realtime";
  const bool packet = c.launch ? c.launch->net == "packet" : records.find("router.json").has_value();
  const double period = realtime ? 1.0 / sc.realtime.control_hz : sc.dt;
  const double dt_rec = period * std::max(sc.record_every, 1);
  c.merged = merge_rows(records, n, realtime ? Grid::kPeriods : Grid::kSteps, dt_rec);
  const bool true_errors = !sc.network.empty() || packet;
  c.metrics = metrics_of(sc, dt_rec, true_errors, c.merged);
  if (c.launch) {  // the launcher's verdict first (a failure wins over an interruption)
    c.interrupted = c.launch->interrupted;
    c.failed = c.launch->failed;
    c.error = c.launch->error;
  }
  ProcessCounters pc;
  for (int i = 0; i <= n; ++i) add_process(c, records, i == 0 ? "plant" : "agent_" + std::to_string(i), pc);
  if (c.launch) {  // the helpers the launcher watched (the packet router): their exits only
    for (const auto& p : c.launch->processes) {
      if (p.name != "plant" && p.name.rfind("agent_", 0) != 0) pc.processes.push_back(launch_process_json(p));
    }
  }
  c.problems.insert(c.problems.begin(), c.merged.problems.begin(), c.merged.problems.end());
  if (!c.problems.empty()) fail_once(c, "records incomplete: " + c.problems.front());

  io::RunInfo& info = c.info;
  info.command = c.launch ? c.launch->command : "collect";
  info.wall_time_s = c.launch ? c.launch->wall_time_s : 0.0;
  info.interrupted = c.interrupted;
  const std::int64_t steps_recorded = c.merged.recorded_steps * std::max(sc.record_every, 1);
  // The plant counts its own periods; in realtime they are 1/plant_hz, the control
  // steps every plant_hz / control_hz of them.
  const std::int64_t ratio =
      realtime ? std::max<std::int64_t>(1, std::llround(sc.realtime.plant_hz / sc.realtime.control_hz)) : 1;
  info.steps_completed = pc.plant_steps >= 0 ? pc.plant_steps / ratio : steps_recorded;
  info.control_period_s = period;
  info.nonfinite_steps = pc.law_nonfinite;
  info.events = io::events_json(pc.events);
  c.attacks = io::attack_events(info.events);
  info.network = network_of(c, packet, records, pc);
  const double steps_run = static_cast<double>(pc.plant_steps >= 0 ? pc.plant_steps : steps_recorded);
  info.extra["distributed"] = distributed_json(c, packet, true_errors, dt_rec, steps_run, pc.processes);
  return c;
}

}  // namespace cefc::tools::run
