#include "core/scenario.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cefc::core {
namespace {
[[noreturn]] void reject(const std::string& key, double value, const std::string& allowed) {
  std::ostringstream s;
  s.precision(17);
  s << key << " = " << value << " (" << allowed << ")";
  throw std::invalid_argument(s.str());
}
void positive(const std::string& key, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) reject(key, v, "must be a finite number > 0");
}
}  // namespace

std::vector<Pose2> paper_robots() { return {{0, 0, 0}, {-4, 2, 0}, {-8, 2, 0}}; }
std::vector<Link> paper_formation() { return {{1.0, 1.5707963267948966}}; }
std::vector<ReferenceSegment> paper_reference() {
  return {{20.0, Vec2(0.3, 0.0)}, {40.0, Vec2(0.0, 0.3)}, {ReferenceSegment{}.until, Vec2(0.3, 0.0)}};
}

const char* to_string(Reading r) { return r == Reading::kDelayed ? "delayed" : "exact"; }
const char* to_string(PlantKind p) { return p == PlantKind::kIdeal ? "ideal" : "swerve"; }

std::int64_t Scenario::steps() const { return std::llround(duration / dt); }

void Scenario::validate() const {
  if (robots.size() < 2) {
    reject("robots (count)", static_cast<double>(robots.size()),
           "at least 2: robot 0, the reference, and a leader");
  }
  for (size_t i = 0; i < robots.size(); ++i) {
    const auto& r = robots[i];
    if (!std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.theta)) {
      reject("robots[" + std::to_string(i) + "]", r.x, "x, y, theta must be finite");
    }
  }
  if (formation.size() < robots.size() - 2) {
    reject("formation (count)", static_cast<double>(formation.size()),
           "one link per follower: " + std::to_string(robots.size() - 2) + " needed");
  }
  for (size_t j = 0; j < formation.size(); ++j) {
    const auto& l = formation[j];
    if (!(l.L >= 0.0) || !std::isfinite(l.L)) reject("formation[" + std::to_string(j) + "].L", l.L, "must be finite and >= 0");
    if (!std::isfinite(l.psi)) reject("formation[" + std::to_string(j) + "].psi", l.psi, "must be finite [rad]");
  }
  ReferenceProfile check(reference);  // throws with the segment's index
  (void)check;
  law.validate();
  positive("limits.v_max", limits.v_max == INFINITY ? 1.0 : limits.v_max);
  positive("time.dt", dt);
  positive("time.duration", duration);
  if (duration < dt) reject("time.duration", duration, "must be >= time.dt");
  if (steps() > 2'000'000'000LL) reject("time.duration", duration, "at most 2e9 steps of time.dt");
  positive("metrics.threshold", threshold);
  if (record_every < 0) reject("record.every", record_every, "must be >= 0 (0 = no trajectory)");
  if (fallback.silent_after < 0) {
    reject("fallback.silent_after", static_cast<double>(fallback.silent_after), "must be >= 0 periods");
  }
  positive("realtime.control_hz", realtime.control_hz);
  positive("realtime.plant_hz", realtime.plant_hz);
  if (realtime.priority < 0 || realtime.priority > 98) {
    reject("realtime.priority", realtime.priority, "must be in [0, 98] (0 = time-shared)");
  }
  if (plant == PlantKind::kSwerve) {
    positive("plant.wheelbase", swerve.geometry.wheelbase);
    positive("plant.track", swerve.geometry.track);
    positive("plant.wheel_speed_max", swerve.wheel_speed_max);
    positive("plant.steer_rate_max", swerve.steer_rate_max);
    positive("plant.k_theta", swerve.k_theta);
  }
}

}  // namespace cefc::core
