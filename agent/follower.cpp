#include "agent/follower.hpp"

#include <cmath>
#include <stdexcept>

#include "core/scenario.hpp"

namespace cefc::agent {

namespace {
bool finite(const core::Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }
}  // namespace

FollowerSetup FollowerSetup::from_scenario(const core::Scenario& sc, int i) {
  FollowerSetup s;
  s.follower = FollowerConfig::from_scenario(sc, i);
  s.robot0_start = sc.robots.front().position();
  return s;
}

void Follower::configure(const FollowerSetup& setup) {
  std::lock_guard<std::mutex> lock(m_);
  if (state_ == State::kActive) throw std::logic_error("configure: the follower is active (deactivate it first)");
  setup.follower.validate();
  if (setup.robot0_from_reference) {
    if (setup.follower.robot != 1) {
      throw std::invalid_argument("robot0_from_reference = true with robot = " +
                                  std::to_string(setup.follower.robot) +
                                  " (only robot 1's predecessor is robot 0)");
    }
    if (setup.follower.reference.empty()) {
      throw std::invalid_argument("robot0_from_reference = true with an empty reference (give the reference segments)");
    }
    if (!finite(setup.robot0_start)) throw std::invalid_argument("robot0_start: must be finite");
  }
  std::optional<core::ReferenceProfile> ref;
  if (!setup.follower.reference.empty()) ref.emplace(setup.follower.reference);
  step_.emplace(setup.follower);  // validated above: does not throw
  setup_ = setup;
  reference_ = std::move(ref);
  state_ = State::kInactive;
}

void Follower::activate(double t) {
  std::lock_guard<std::mutex> lock(m_);
  if (state_ != State::kInactive) throw std::logic_error("activate: the follower is not configured and inactive");
  if (!std::isfinite(t)) throw std::invalid_argument("activate: time must be finite");
  t0_ = last_t_ = t;
  updated_ = false;
  pose_.reset();
  pred_ = follower_ = core::HeldSample{};
  robot0_ = setup_.robot0_start;
  published_ = NeighbourState{};
  state_ = State::kActive;
}

void Follower::deactivate() {
  std::lock_guard<std::mutex> lock(m_);
  if (state_ == State::kActive) state_ = State::kInactive;
}

void Follower::reset() {
  std::lock_guard<std::mutex> lock(m_);
  state_ = State::kUnconfigured;
  step_.reset();
  reference_.reset();
}

Follower::State Follower::state() const {
  std::lock_guard<std::mutex> lock(m_);
  return state_;
}

std::int64_t Follower::period_index(double t) const {
  return static_cast<std::int64_t>(std::floor((t - t0_) / setup_.follower.period_s + 0.5));
}

core::HeldSample Follower::held(std::int64_t tick, std::int64_t received, const NeighbourState& s) {
  core::HeldSample h;
  h.p = s.p;
  h.v = s.v;
  h.tick = tick;
  h.received = received;
  h.relay = s.relay;
  return h;
}

std::int64_t Follower::arrival_period() const {
  // A sample delivered after update k is there for update k + 1 (age 0 at k + 1).
  return updated_ ? period_index(last_t_) + 1 : 0;
}

void Follower::on_pose(double t, const core::Vec2& p) {
  std::lock_guard<std::mutex> lock(m_);
  if (state_ != State::kActive || !std::isfinite(t) || !finite(p)) return;
  pose_ = p;
}

void Follower::on_predecessor(double t, const NeighbourState& s) {
  std::lock_guard<std::mutex> lock(m_);
  if (state_ != State::kActive || !std::isfinite(t) || !finite(s.p) || !finite(s.v)) return;
  const std::int64_t k = period_index(t);
  if (k >= pred_.tick) pred_ = held(k, arrival_period(), s);  // never older than what is held
}

void Follower::on_follower(double t, const NeighbourState& s) {
  std::lock_guard<std::mutex> lock(m_);
  if (state_ != State::kActive || !std::isfinite(t) || !finite(s.p) || !finite(s.v)) return;
  const std::int64_t k = period_index(t);
  if (k >= follower_.tick) follower_ = held(k, arrival_period(), s);
}

FollowerCommand Follower::zero(std::string why) {
  published_.v = core::Vec2::Zero();
  FollowerCommand c;
  c.error = std::move(why);
  return c;
}

FollowerCommand Follower::update(double t, double period) {
  std::lock_guard<std::mutex> lock(m_);
  if (state_ != State::kActive) return zero("update: the follower is not active (configure and activate it)");
  if (!std::isfinite(t) || !(period > 0.0) || !std::isfinite(period)) {
    return zero("update: time and period must be finite and period > 0 (t = " + std::to_string(t) +
                ", period = " + std::to_string(period) + ")");
  }
  if (updated_ && !(t > last_t_)) {
    return zero("update: time must increase (t = " + std::to_string(t) + " after " + std::to_string(last_t_) + ")");
  }
  if (!pose_) return zero("update: no pose yet (call on_pose first)");
  const std::int64_t k = period_index(t);
  if (setup_.robot0_from_reference) {
    // Robot 0 moves with the reference, integrated on the host's periods (eq. 5).
    if (updated_) robot0_ += (t - last_t_) * reference_->velocity(last_t_ - t0_);
    NeighbourState r0;
    r0.p = robot0_;
    r0.v = reference_->velocity(t - t0_);
    pred_ = held(k, k, r0);
  }
  updated_ = true;
  last_t_ = t;
  const FollowerOutput& out = step_->step(*pose_, pred_, setup_.follower.has_follower ? &follower_ : nullptr, k);
  FollowerCommand c;
  c.v = out.v_world;
  c.mode = out.mode;
  c.law = out.law;
  if (out.status != core::LawStatus::kOk) {
    c.v = core::Vec2::Zero();
    c.error = "update: the law's inputs were not finite (zero commanded)";
  }
  published_.p = *pose_;
  published_.v = c.v;
  published_.relay = out.law.relay;
  return c;
}

const FollowerOutput& Follower::inactive_output() noexcept {
  inactive_ = FollowerOutput{};
  inactive_.mode = core::ViewMode::kHold;
  return inactive_;
}

const FollowerOutput& Follower::step(const core::Vec2& p_self, NeighbourTracker& tracker,
                                     std::int64_t period) noexcept {
  if (state_ != State::kActive) return inactive_output();
  return step_->step(p_self, tracker, period);
}

const FollowerOutput& Follower::step(const core::Vec2& p_self, const core::HeldSample& pred,
                                     const core::HeldSample* follower, std::int64_t period) noexcept {
  if (state_ != State::kActive) return inactive_output();
  return step_->step(p_self, pred, follower, period);
}

const FollowerOutput& Follower::last() const { return step_ ? step_->last() : inactive_; }

std::int64_t Follower::hold_steps() const { return step_ ? step_->hold_steps() : 0; }
std::int64_t Follower::tail_steps() const { return step_ ? step_->tail_steps() : 0; }
std::int64_t Follower::law_nonfinite() const { return step_ ? step_->law_nonfinite() : 0; }

NeighbourState Follower::published() const {
  std::lock_guard<std::mutex> lock(m_);
  return published_;
}

}  // namespace cefc::agent
