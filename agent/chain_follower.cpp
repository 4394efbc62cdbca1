#include "agent/chain_follower.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "agent/neighbour_tracker.hpp"
#include "core/formation.hpp"

namespace cefc::agent {

void FollowerConfig::validate() const {
  law.validate();
  if (!(limits.v_max > 0.0)) {
    throw std::invalid_argument("limits.v_max = " + std::to_string(limits.v_max) +
                                " (must be > 0; infinity: no limit)");
  }
  if (fallback.silent_after < 0) {
    throw std::invalid_argument("fallback.silent_after = " +
                                std::to_string(fallback.silent_after) + " (must be >= 0)");
  }
  if (fallback.predict_horizon < 0) {
    throw std::invalid_argument("fallback.predict_horizon = " +
                                std::to_string(fallback.predict_horizon) +
                                " (must be >= 0; 0 = no prediction)");
  }
  if (fallback.alive_lease < 0) {
    throw std::invalid_argument("fallback.alive_lease = " + std::to_string(fallback.alive_lease) +
                                " (must be >= 0)");
  }
  if (!(period_s > 0.0) || !std::isfinite(period_s)) {
    throw std::invalid_argument("period_s = " + std::to_string(period_s) + " (must be > 0)");
  }
  if (robot < 1) {
    throw std::invalid_argument("robot = " + std::to_string(robot) + " (must be >= 1)");
  }
  if (!reference.empty()) (void)core::ReferenceProfile(reference);  // throws naming the segment
  if (law.kind == core::LawKind::kMeetDelay) {
    if (reference.empty()) {
      throw std::invalid_argument("reference: empty (law meet_delay needs robot 0's reference profile)");
    }
    if (chain_n < robot) {
      throw std::invalid_argument("chain_n = " + std::to_string(chain_n) + " (law meet_delay needs n >= robot = " +
                                  std::to_string(robot) + ")");
    }
  }
  if (!core::is_finite(offset)) throw std::invalid_argument("offset: must be finite");
  if (has_follower && !core::is_finite(offset_follower)) {
    throw std::invalid_argument("offset_follower: must be finite");
  }
}

FollowerConfig FollowerConfig::from_scenario(const core::Scenario& sc, int i) {
  const int n = sc.n();
  if (i < 1 || i > n) {
    throw std::invalid_argument("robot = " + std::to_string(i) + " (must be in [1, " +
                                std::to_string(n) + "], the scenario's followers)");
  }
  const core::FormationChain chain(n, sc.formation);
  FollowerConfig c;
  c.law = sc.law;
  c.limits = sc.limits;
  c.fallback = sc.fallback;
  c.period_s = sc.dt;
  c.robot = i;
  c.chain_n = n;
  c.reference = sc.reference;
  c.offset = chain.offsets()[static_cast<std::size_t>(i)];
  c.has_follower = i < n;
  c.offset_follower =
      c.has_follower ? chain.offsets()[static_cast<std::size_t>(i + 1)] : core::Vec2::Zero();
  return c;
}

ChainFollower::ChainFollower(const FollowerConfig& config) : cfg_(config) {
  cfg_.validate();
  if (!cfg_.reference.empty()) reference_.emplace(cfg_.reference);
}

const FollowerOutput& ChainFollower::step(const core::Vec2& p_self, const core::HeldSample& pred,
                                          const core::HeldSample* follower,
                                          std::int64_t now) noexcept {
  const core::Vec2 off_f = cfg_.has_follower ? cfg_.offset_follower : core::Vec2::Zero();
  out_.mode = core::build_view(p_self, cfg_.offset, off_f, pred,
                               cfg_.has_follower ? follower : nullptr, now, cfg_.fallback,
                               core::ViewContext{cfg_.robot, cfg_.period_s, reference_ ? &*reference_ : nullptr,
                                                 cfg_.law.kind, cfg_.chain_n},
                               view_);
  if (out_.mode == core::ViewMode::kHold) ++hold_;
  if (out_.mode == core::ViewMode::kTail) ++tail_;
  out_.status = core::control_step(cfg_.law, out_.mode, view_, out_.law);
  if (out_.status != core::LawStatus::kOk) ++nonfinite_;
  out_.v_world = core::saturate(out_.law.v, cfg_.limits);
  return out_;
}

const FollowerOutput& ChainFollower::step(const core::Vec2& p_self, NeighbourTracker& tracker,
                                          std::int64_t now) noexcept {
  step(p_self, tracker.predecessor(), tracker.follower(), now);
  tracker.note_mode(out_.mode);
  return out_;
}

}  // namespace cefc::agent
