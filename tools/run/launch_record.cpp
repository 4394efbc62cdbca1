#include "tools/run/launch_record.hpp"

#include <stdexcept>

namespace cefc::tools::run {

using json = nlohmann::json;

json to_json(const LaunchRecord& r) {
  json procs = json::array();
  for (const ProcessRecord& p : r.processes) {
    json j = {{"name", p.name},           {"pid", p.pid},       {"exit", p.exit},
              {"exit_code", p.exit_code}, {"signal", p.signal}, {"stopped_by_run", p.stopped_by_run},
              {"log", p.log}};
    if (!p.earlier.empty()) j["earlier_incarnations"] = p.earlier;
    procs.push_back(std::move(j));
  }
  return {{"command", r.command},
          {"mode", r.mode},
          {"net", r.net},
          {"domain", r.domain},
          {"dds_config", r.dds_config},
          {"secure", r.secure},
          {"supervise", r.supervise},
          {"readiness", "dds"},
          {"wall_time_s", r.wall_time_s},
          {"start_to_ready_s", r.ready_s >= 0 ? json(r.ready_s) : json(nullptr)},
          {"run_s", r.run_s},
          {"interrupted", r.interrupted},
          {"failed", r.failed},
          {"error", r.error.empty() ? json(nullptr) : json(r.error)},
          {"processes", procs},
          {"packet", r.packet},
          {"scenario", r.scenario_yaml}};
}

namespace {

template <typename T>
T field(const json& j, const char* key, const std::string& file) {
  if (!j.is_object() || !j.contains(key)) throw std::invalid_argument(file + ": no \"" + std::string(key) + "\"");
  try {
    return j.at(key).get<T>();
  } catch (const json::exception&) {
    throw std::invalid_argument(file + ": \"" + std::string(key) + "\" = " + j.at(key).dump() + " has the wrong type");
  }
}

}  // namespace

LaunchRecord launch_record_from_json(const json& j, const std::string& file) {
  LaunchRecord r;
  r.command = field<std::string>(j, "command", file);
  r.mode = field<std::string>(j, "mode", file);
  r.net = field<std::string>(j, "net", file);
  r.domain = field<int>(j, "domain", file);
  r.dds_config = field<std::string>(j, "dds_config", file);
  r.secure = field<json>(j, "secure", file);
  r.supervise = field<std::string>(j, "supervise", file);
  r.wall_time_s = field<double>(j, "wall_time_s", file);
  const json ready = field<json>(j, "start_to_ready_s", file);
  r.ready_s = ready.is_number() ? ready.get<double>() : -1.0;
  r.run_s = field<double>(j, "run_s", file);
  r.interrupted = field<bool>(j, "interrupted", file);
  r.failed = field<bool>(j, "failed", file);
  const json error = field<json>(j, "error", file);
  r.error = error.is_string() ? error.get<std::string>() : "";
  for (const json& pj : field<json>(j, "processes", file)) {
    ProcessRecord p;
    const std::string where = file + " processes[" + std::to_string(r.processes.size()) + "]";
    p.name = field<std::string>(pj, "name", where);
    p.pid = field<int>(pj, "pid", where);
    p.exit = field<std::string>(pj, "exit", where);
    p.exit_code = field<int>(pj, "exit_code", where);
    p.signal = field<int>(pj, "signal", where);
    p.stopped_by_run = field<bool>(pj, "stopped_by_run", where);
    p.log = field<std::string>(pj, "log", where);
    if (pj.contains("earlier_incarnations")) p.earlier = field<std::vector<std::string>>(pj, "earlier_incarnations", where);
    r.processes.push_back(std::move(p));
  }
  r.packet = field<json>(j, "packet", file);
  r.scenario_yaml = field<std::string>(j, "scenario", file);
  return r;
}

}  // namespace cefc::tools::run
