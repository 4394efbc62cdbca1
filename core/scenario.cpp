#include "core/scenario.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/scenario_schema.hpp"

namespace cefc::core {

std::vector<Pose2> paper_robots() { return {{0, 0, 0}, {-4, 2, 0}, {-8, 2, 0}}; }
std::vector<Link> paper_formation() { return {{1.0, 1.5707963267948966}}; }
std::vector<ReferenceSegment> paper_reference() {
  return {{20.0, Vec2(0.3, 0.0)}, {40.0, Vec2(0.0, 0.3)}, {ReferenceSegment{}.until, Vec2(0.3, 0.0)}};
}

const char* to_string(Reading r) { return r == Reading::kDelayed ? "delayed" : "exact"; }
const char* to_string(PlantKind p) { return p == PlantKind::kIdeal ? "ideal" : "swerve"; }
const char* to_string(PredictModel m) { return m == PredictModel::kConstant ? "constant" : "reference"; }

std::string to_string(const ParamError& e) { return e.key + " = " + e.value + " (" + e.rule + ")"; }

std::int64_t Scenario::steps() const {
  const double r = duration / dt;
  // llround of a value beyond int64 is undefined; 9.2e18 is below INT64_MAX.
  if (!(r < 9.2e18)) return std::numeric_limits<std::int64_t>::max();
  return std::llround(r);
}

namespace {
std::string count(std::size_t n, const char* what) { return std::to_string(n) + " " + what; }
}  // namespace

std::vector<ParamError> Scenario::check() const {
  using schema::value_text;
  std::vector<ParamError> err;
  auto add = [&](std::string key, std::string value, std::string rule) {
    err.push_back({std::move(key), std::move(value), std::move(rule)});
  };
  if (robots.size() < 2) add("robots", count(robots.size(), "pose(s)"), "at least 2: robot 0, the reference, and a leader");
  if (formation.size() + 2 < robots.size()) {
    add("formation", count(formation.size(), "link(s) for ") + count(robots.size() - 2, "followers"),
        "one link {L, psi} per follower, robots 2..n, needed");
  }
  if (reference.empty()) add("reference", "[]", "at least one segment {v: [vx, vy]}");

  // Every key's range, from the table; list keys for every item.
  const std::size_t law_errors_before = err.size();
  for (const auto& p : schema::params()) {
    if (!p.get || (p.applies && !p.applies(*this))) continue;
    schema::for_each_value(*this, p, [&](const std::string& key, const schema::Value& v) {
      if (auto rule = schema::violation(p, v); !rule.empty()) add(key, value_text(v), rule);
    });
  }
  bool law_ok = true;
  for (std::size_t e = law_errors_before; e < err.size(); ++e) law_ok = law_ok && err[e].key.rfind("law.", 0) != 0;
  if (law_ok) {
    try {
      law.validate();  // rules core/laws.cpp adds for its laws
    } catch (const std::invalid_argument& e) {
      add("law", std::string("\"") + to_string(law.kind) + "\"", e.what());
    }
  }

  // Rules between keys.
  for (std::size_t j = 1; j < reference.size(); ++j) {
    if (!(reference[j].until > reference[j - 1].until)) {
      add("reference[" + std::to_string(j) + "].until", schema::number_text(reference[j].until),
          "must be greater than reference[" + std::to_string(j - 1) + "].until, " +
              schema::number_text(reference[j - 1].until));
    }
  }
  if (dt > 0.0 && duration > 0.0 && std::isfinite(dt) && std::isfinite(duration)) {
    if (duration < dt) add("time.duration", schema::number_text(duration), "must be >= time.dt");
    if (!(duration / dt <= 2e9)) add("time.duration", schema::number_text(duration), "at most 2e9 steps of time.dt");
  }
  const int n = this->n();
  const std::string link_rule =
      "allowed: a directed link \"from->to\" between neighbours, to in 1.." + std::to_string(n);
  for (const auto& [name, spec] : network.links) {
    if (!schema::is_link_name(name, n)) add("network.links." + name, value_text(name), link_rule);
  }
  for (std::size_t j = 0; j < network.windows.size(); ++j) {
    const auto& w = network.windows[j];
    const std::string key = "network.windows[" + std::to_string(j) + "]";
    if (!(w.to > w.from)) add(key + ".to", schema::number_text(w.to), "must be greater than from");
    for (std::size_t m = 0; m < w.links.size(); ++m) {
      if (!schema::is_link_name(w.links[m], n)) {
        add(key + ".links[" + std::to_string(m) + "]", value_text(w.links[m]), link_rule);
      }
    }
  }
  return err;
}

void Scenario::validate() const {
  const auto err = check();
  if (!err.empty()) throw std::invalid_argument(to_string(err.front()));
}

}  // namespace cefc::core
