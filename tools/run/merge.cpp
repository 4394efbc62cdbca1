#include "tools/run/merge.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "core/formation.hpp"

namespace cefc::tools::run {

namespace fs = std::filesystem;

std::optional<nlohmann::json> read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::string incarnation_file(const std::string& file, int k) {
  const auto dot = file.rfind('.');
  return file.substr(0, dot) + ".run" + std::to_string(k) + (dot == std::string::npos ? "" : file.substr(dot));
}

// Every robot_<i>.csv, and the robot_<i>.run<k>.csv of a restarted agent's earlier
// incarnations (killed: a torn last row is dropped), rows ordered by step then robot
// (the `cefc sim` order).
Merged merge_rows(const fs::path& out, int n) {
  Merged m;
  for (int i = 0; i <= n; ++i) {
    for (int k = 1;; ++k) {
      const fs::path f = out / incarnation_file("robot_" + std::to_string(i) + ".csv", k);
      std::error_code ec;
      if (!fs::exists(f, ec)) break;
      try {
        auto rows = io::read_trajectory_csv(f, io::TornTail::kDrop);
        m.rows.insert(m.rows.end(), rows.begin(), rows.end());
      } catch (const std::exception& e) {
        m.problems.push_back(e.what());
      }
    }
    const fs::path f = out / ("robot_" + std::to_string(i) + ".csv");
    std::error_code ec;
    if (!fs::exists(f, ec)) {
      m.problems.push_back(f.filename().string() + " missing");
      continue;
    }
    try {
      auto rows = io::read_trajectory_csv(f);
      m.rows.insert(m.rows.end(), rows.begin(), rows.end());
    } catch (const std::exception& e) {
      m.problems.push_back(e.what());
    }
  }
  std::stable_sort(m.rows.begin(), m.rows.end(), [](const auto& a, const auto& b) {
    return a.t < b.t || (a.t == b.t && a.robot < b.robot);
  });
  return m;
}

// The robot's own law output as it recorded it: e, E, q and V straight from its row,
// never recomputed (a merge that re-derived V would hide an agent computing it wrongly).
core::LawOutput law_of(const io::TrajectoryRow& r) {
  core::LawOutput o;
  o.e = r.e;
  o.E = r.E;
  o.q = r.q;
  o.V = r.V;
  return o;
}

// Metrics over the recorded steps: rows grouped by step (t / (dt * every)), a robot
// missing from a step keeps its last row (realtime rows are not aligned in time).
// `true_errors`: e of every robot is recomputed from the rows' positions,
// core::with_true_error(law, p_{i-1}, offset_i, p_i), as the simulator does in networked
// runs (sim/simulator.cpp step_networked): the rows' e is each robot's own view, taken
// from stale samples when a network delays them. In realtime the neighbours' rows of one
// bucket may be up to a control period apart: that skew is part of the true error.
// Without a network in lockstep the rows' e already is the true error (bit for bit).
std::optional<core::Metrics> metrics_of(const core::Scenario& sc, double dt_rec, bool true_errors, Merged& m) {
  const int n = sc.n();
  if (sc.record_every <= 0 || m.rows.empty()) return std::nullopt;
  const core::FormationChain chain(n, sc.formation);
  core::MetricsAccumulator acc(n, dt_rec, sc.threshold);
  std::vector<core::LawOutput> held(static_cast<size_t>(n) + 1), truth(static_cast<size_t>(n) + 1);
  std::vector<core::Vec2> pos(static_cast<size_t>(n) + 1, core::Vec2::Zero());
  std::vector<bool> seen(static_cast<size_t>(n) + 1, false);
  const int first = true_errors ? 0 : 1;  // true errors need robot 0's positions too
  int seen_count = 0;  // robots first..n with a row so far
  std::int64_t k = 0;
  size_t j = 0;
  while (j < m.rows.size()) {
    const auto bucket = std::llround(m.rows[j].t / dt_rec);
    for (; j < m.rows.size() && std::llround(m.rows[j].t / dt_rec) == bucket; ++j) {
      const auto& r = m.rows[j];
      if (r.robot < first || r.robot > n) continue;
      const auto i = static_cast<size_t>(r.robot);
      if (r.robot > 0) held[i] = law_of(r);
      pos[i] = core::Vec2(r.pose.x, r.pose.y);
      if (!seen[i]) {
        seen[i] = true;
        ++seen_count;
      }
    }
    if (seen_count != n + 1 - first) continue;
    if (true_errors) {
      for (int i = 1; i <= n; ++i) {
        const auto u = static_cast<size_t>(i);
        truth[u] = core::with_true_error(held[u], pos[u - 1], chain.offset(i), pos[u]);
      }
      acc.add(k++, truth.data());
    } else {
      acc.add(k++, held.data());
    }
  }
  m.recorded_steps = k;
  if (k == 0) return std::nullopt;
  return acc.finish();
}

// One link's counters from its JSON object (agent_<i>.json "network" or the router's
// counters file); missing fields are 0.
netem::LinkCounters counters_from_json(const nlohmann::json& c) {
  auto get = [&c](const char* f) { return c.value(f, std::uint64_t{0}); };
  netem::LinkCounters l;
  l.sent = get("sent");
  l.delivered = get("delivered");
  l.dropped = get("dropped");
  l.limit_drops = get("limit_drops");
  l.duplicated = get("duplicated");
  l.reordered = get("reordered");
  l.delayed = get("delayed");
  l.corrupted = get("corrupted");
  return l;
}

// The union of the agents' agent_<i>.json "network" objects (the links into each robot),
// as the simulator's counters map (sim::NetemSampleNetwork::counters()).
std::map<std::string, netem::LinkCounters> agent_link_counters(const fs::path& out, int n) {
  std::map<std::string, netem::LinkCounters> links;
  for (int i = 1; i <= n; ++i) {
    const auto j = read_json(out / ("agent_" + std::to_string(i) + ".json"));
    if (!j || !j->is_object() || !j->contains("network") || !(*j)["network"].is_object()) continue;
    for (const auto& [key, c] : (*j)["network"].items()) {
      if (!c.is_object()) continue;
      const netem::LinkCounters l = counters_from_json(c);
      links[key] = l;
    }
  }
  return links;
}

void write_trajectory(const fs::path& out, const Merged& m) {
  io::TrajectoryCsvWriter csv(out / "trajectory.csv");
  for (const auto& r : m.rows) csv.write_row(r.t, r.robot, r.pose, r.v, law_of(r));
  csv.flush();
}

}  // namespace cefc::tools::run
