#include "deploy/fleet/follower_controller.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cefc::fleet {

void FollowerConfig::validate() const {
  law.validate();
  if (!(limits.v_max > 0.0)) {
    throw std::invalid_argument("FollowerConfig.limits.v_max = " + std::to_string(limits.v_max) +
                                ": must be > 0 (infinity: no limit)");
  }
  if (fallback.silent_after < 0) {
    throw std::invalid_argument("FollowerConfig.fallback.silent_after = " +
                                std::to_string(fallback.silent_after) + ": must be >= 0");
  }
  if (!core::is_finite(offset)) throw std::invalid_argument("FollowerConfig.offset: must be finite");
  if (has_follower && !core::is_finite(offset_follower)) {
    throw std::invalid_argument("FollowerConfig.offset_follower: must be finite");
  }
}

FollowerController::FollowerController(const FollowerConfig& config) : cfg_(config) {
  cfg_.validate();
}

FollowerCommand FollowerController::update(const core::Vec2& p_self, std::int64_t now) const {
  FollowerCommand c;
  core::RobotView view;
  const core::Vec2 off_f = cfg_.has_follower ? cfg_.offset_follower : core::Vec2::Zero();
  c.mode = core::build_view(p_self, cfg_.offset, off_f, pred_,
                            cfg_.has_follower ? &follower_ : nullptr, now, cfg_.fallback, view);
  c.status = core::control_step(cfg_.law, c.mode, view, c.law);
  if (c.status == core::LawStatus::kOk) c.v_world = core::saturate(c.law.v, cfg_.limits);
  return c;
}

}  // namespace cefc::fleet
