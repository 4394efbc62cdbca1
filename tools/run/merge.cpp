#include "tools/run/merge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/formation.hpp"

namespace cefc::tools::run {

namespace fs = std::filesystem;

namespace {

// The rows of one robot file. `earlier`: an earlier incarnation, killed, so a torn last
// row is expected and dropped. Otherwise a torn or malformed file is a problem naming
// it, and the rows before a torn last line are still used.
std::vector<io::TrajectoryRow> read_rows(const fs::path& f, bool earlier, std::vector<std::string>& problems) {
  if (earlier) {
    try {
      return io::read_trajectory_csv(f, io::TornTail::kDrop);
    } catch (const std::exception& e) {
      problems.push_back(e.what());
      return {};
    }
  }
  try {
    return io::read_trajectory_csv(f);
  } catch (const std::exception& e) {
    problems.push_back(e.what());
  }
  try {
    return io::read_trajectory_csv(f, io::TornTail::kDrop);
  } catch (const std::exception&) {
    return {};  // malformed before its end: named above, nothing of it is used
  }
}

// One file's rows with their periods: llround(t_0 / P) + llround((t_j - t_0) / P).
void add_file_rows(std::vector<std::pair<std::int64_t, io::TrajectoryRow>>& out,
                   const std::vector<io::TrajectoryRow>& rows, double period_s) {
  if (rows.empty()) return;
  const double t0 = rows.front().t;
  const std::int64_t k0 = std::llround(t0 / period_s);
  for (const auto& r : rows) out.emplace_back(k0 + std::llround((r.t - t0) / period_s), r);
}

using Timeline = std::vector<std::pair<std::int64_t, io::TrajectoryRow>>;

// Grid::kPeriods: every period from the first with a row of every robot (that has rows)
// to robot 0's last, one row per robot, held or superseded as merge.hpp says.
void grid_by_period(std::vector<Timeline>& robots, Merged& m) {
  std::int64_t first = std::numeric_limits<std::int64_t>::min(), last = first;
  for (auto& tl : robots) {
    std::stable_sort(tl.begin(), tl.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    if (tl.empty()) continue;
    first = std::max(first, tl.front().first);
    last = std::max(last, tl.back().first);
  }
  if (robots.empty() || first > last) return;
  if (!robots[0].empty()) last = std::max(first - 1, robots[0].back().first);
  std::vector<size_t> next(robots.size(), 0);
  for (std::int64_t k = first; k <= last; ++k) {
    for (size_t i = 0; i < robots.size(); ++i) {
      const Timeline& tl = robots[i];
      size_t& j = next[i];
      while (j < tl.size() && tl[j].first <= k) ++j;
      if (j == 0) continue;  // a robot without rows (a problem already)
      m.rows.push_back(tl[j - 1].second);
      m.period.push_back(k);
    }
  }
  for (const auto& tl : robots) {
    if (tl.empty()) continue;
    std::int64_t in_range = 0, own = 0, prev = first - 1;
    for (const auto& [k, r] : tl) {
      if (k < first || k > last) {
        ++m.dropped;
        continue;
      }
      ++in_range;
      own += k != prev ? 1 : 0;
      prev = k;
    }
    m.superseded += in_range - own;
    m.held += (last - first + 1) - own;
  }
}

}  // namespace

// Every robot_<i>.csv and the robot_<i>.run<k>.csv of a restarted agent's earlier
// incarnations, ordered as merge.hpp says.
Merged merge_rows(const Records& records, int n, Grid grid, double period_s) {
  Merged m;
  std::vector<Timeline> robots(static_cast<size_t>(n) + 1);
  std::vector<io::TrajectoryRow> all;
  for (int i = 0; i <= n; ++i) {
    const std::string name = "robot_" + std::to_string(i) + ".csv";
    std::vector<std::pair<fs::path, bool>> files;
    for (int k = 1;; ++k) {
      const auto f = records.find(incarnation_file(name, k));
      if (!f) break;
      files.emplace_back(*f, true);
    }
    if (const auto f = records.find(name)) {
      files.emplace_back(*f, false);
    } else {
      m.problems.push_back(name + " missing");
    }
    for (const auto& [f, earlier] : files) {
      const auto rows = read_rows(f, earlier, m.problems);
      add_file_rows(robots[static_cast<size_t>(i)], rows, period_s);
      all.insert(all.end(), rows.begin(), rows.end());
    }
  }
  if (grid == Grid::kPeriods) {
    grid_by_period(robots, m);
    return m;
  }
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
    return a.t < b.t || (a.t == b.t && a.robot < b.robot);
  });
  m.rows = std::move(all);
  m.period.reserve(m.rows.size());
  for (const auto& r : m.rows) m.period.push_back(std::llround(r.t / period_s));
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

// Metrics over the merged periods (Merged::period), a robot missing from a period keeps
// its last row.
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
    const std::int64_t bucket = m.period[j];
    for (; j < m.rows.size() && m.period[j] == bucket; ++j) {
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

// The union of the agents' counters' "network" objects (the links into each robot), as
// the simulator's counters map (sim::NetemSampleNetwork::counters()).
std::map<std::string, netem::LinkCounters> agent_link_counters(const std::vector<nlohmann::json>& agents) {
  std::map<std::string, netem::LinkCounters> links;
  for (const auto& j : agents) {
    if (!j.is_object() || !j.contains("network") || !j["network"].is_object()) continue;
    for (const auto& [key, c] : j["network"].items()) {
      if (c.is_object()) links[key] = counters_from_json(c);
    }
  }
  return links;
}

// The router's per-link counters file (Router::dump_counters): {"links": {"i->j": {...}}}.
std::map<std::string, netem::LinkCounters> router_link_counters(const nlohmann::json& j) {
  std::map<std::string, netem::LinkCounters> links;
  if (!j.is_object() || !j.contains("links") || !j["links"].is_object()) return links;
  for (const auto& [key, c] : j["links"].items()) {
    if (!c.is_object()) continue;
    const netem::LinkCounters l = counters_from_json(c);
    links[key] = l;
  }
  return links;
}

void write_trajectory(const fs::path& out, const Merged& m) {
  const fs::path part = out / ".trajectory.csv.partial";
  {
    io::TrajectoryCsvWriter csv(part);
    for (const auto& r : m.rows) csv.write_row(r.t, r.robot, r.pose, r.v, law_of(r));
    csv.flush();
  }
  std::error_code ec;
  fs::rename(part, out / "trajectory.csv", ec);
  if (ec) throw std::runtime_error("cannot rename " + part.string() + " to trajectory.csv: " + ec.message());
}

}  // namespace cefc::tools::run
