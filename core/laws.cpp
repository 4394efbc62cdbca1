#include "core/laws.hpp"

#include <cstring>
#include <sstream>
#include <stdexcept>

namespace cefc::core {
namespace {
void require_positive(const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    std::ostringstream s;
    s << field << " = " << value << " (must be a finite number > 0)";
    throw std::invalid_argument(s.str());
  }
}
}  // namespace

void LawParams::validate() const {
  require_positive("law.k", k);
  if (kind == LawKind::kCoupled) require_positive("law.q", q);
  if (kind == LawKind::kAdaptive) require_positive("law.kd", kd);
  if (kind == LawKind::kMeet || (kind == LawKind::kMeetDelay && !schedule)) require_positive("law.beta", beta);
  if (relays(kind)) require_positive("law.vtrack", vtrack);
}

const char* to_string(LawKind kind) {
  switch (kind) {
    case LawKind::kBaseline: return "baseline";
    case LawKind::kCoupled: return "coupled";
    case LawKind::kAdaptive: return "adaptive";
    case LawKind::kMeet: return "meet";
    case LawKind::kMeetDelay: return "meet_delay";
  }
  return "?";
}

LawKind law_kind_from_string(const char* name) {
  if (std::strcmp(name, "baseline") == 0) return LawKind::kBaseline;
  if (std::strcmp(name, "coupled") == 0) return LawKind::kCoupled;
  if (std::strcmp(name, "adaptive") == 0) return LawKind::kAdaptive;
  if (std::strcmp(name, "meet") == 0) return LawKind::kMeet;
  if (std::strcmp(name, "meet_delay") == 0) return LawKind::kMeetDelay;
  throw std::invalid_argument(std::string("law.name = ") + name +
                              " (allowed: baseline | coupled | adaptive | meet | meet_delay)");
}

namespace {

// Robot 0's reference velocity of step m (0 before step 0), as the leader reads v_0.
Vec2 reference_at(const RobotView& in, std::int64_t m) {
  if (m < 0 || in.reference == nullptr) return Vec2::Zero();
  return in.reference->velocity(step_time(m, in.period_s));
}

// Neighbour j's position at the step of its relay (its sample's step t - 1: the sample
// holds p_j(t) and v_j(t-1)), advanced to `now` over age + 1 steps with the common
// velocity clamp(r(m - 1) + u) of each step m.
Vec2 advance_common(const LawParams& law, const RobotView& in, const Vec2& p, const Vec2& v,
                    std::int64_t age, const Vec2& u) {
  const double dt = in.period_s;
  Vec2 q = p - dt * v;
  for (std::int64_t m = in.now - age - 1; m < in.now; ++m) q += dt * meet_cap(law, reference_at(in, m - 1) + u);
  return q;
}

}  // namespace

void meet_delay_law(const LawParams& law, const RobotView& in, LawOutput& out) {
  Relay& r = out.relay;
  if (in.is_leader) {  // e_1 from robot 0 at now (exact), u = k beta e_1
    const std::int64_t a_f = in.has_follower ? in.follower_age : 0;
    r.c = law.k * meet_delay_beta(law, in.chain_n, a_f, in.period_s) * out.e;
    r.F = Vec2::Zero();
  } else {
    r.c = in.pred_relay.c;
    out.e = position_error(advance_common(law, in, in.p_pred, in.v_pred, in.pred_age, r.c), in.offset,
                           in.p_self);
    r.F = in.pred_relay.F + out.e;
  }
  r.B = Vec2::Zero();
  if (in.has_follower) {
    const Vec2 p_f = advance_common(law, in, in.p_follower, in.v_follower, in.follower_age, r.c);
    r.B = in.follower_relay.B + position_error(in.p_self, in.offset_follower, p_f);
  }
  out.E = 0.5 * (r.F - r.B);
  out.q = 0.0;
  out.v = meet_cap(law, reference_at(in, in.now - 1) + r.c) + law.k * out.E;
  out.V = 0.5 * out.e.squaredNorm();
}

}  // namespace cefc::core
