#include "core/presets.hpp"

namespace cefc::core {

Scenario chain6_scenario() {
  Scenario s;
  s.robots = {{0, 0, 0}, {-4, 2, 0}, {-8, 2, 0}, {-12, 2, 0}, {-16, 2, 0}, {-20, 2, 0}, {-24, 2, 0}};
  s.formation = {{1.0, 1.5707963267948966},
                 {1.5, 3.141592653589793},
                 {1.0, -2.356194490192345},
                 {2.0, 3.141592653589793},
                 {1.2, 2.0943951023931953}};
  s.law.kind = LawKind::kCoupled;
  s.law.q = 1.0;
  s.duration = 100.0;
  return s;
}

void generate_chain(Scenario& s, int n, const Pose2& leader, const Vec2& step, const Link& link) {
  s.robots.assign(1, Pose2{});
  s.robots.push_back(leader);
  for (int i = 2; i <= n; ++i) {
    const Pose2& prev = s.robots.back();
    s.robots.push_back({prev.x + step.x(), prev.y + step.y(), leader.theta});
  }
  s.formation.assign(static_cast<size_t>(n - 1), link);
}

void paper_chain(Scenario& s, int n) {
  generate_chain(s, n, {-4.0, 2.0, 0.0}, {-4.0, 0.0}, {1.0, 1.5707963267948966});
}

Scenario long_chain_scenario(int n, LawKind kind, const std::string& network) {
  Scenario s;
  s.law.kind = kind;
  s.record_every = 0;
  paper_chain(s, n);
  s.duration = 6.0 * n + 150.0;
  s.network.default_spec = network;
  return s;
}

}  // namespace cefc::core
