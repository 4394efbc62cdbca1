// ChainFollower: THE one-robot control step of cefc, used by sim::Simulator (networked
// step), the agent's lockstep driver and realtime loop, and embeddings. No DDS, no
// logging, no files, no allocation.
//
// Inputs per step: the robot's own position p_i [m, world], the neighbour samples it
// holds (core::HeldSample: p_j, v_j of the step before, the tick they were published at
// and the step/period they arrived at; normally from a NeighbourTracker), and `now`
// (step or period index). Output: the saturated world velocity v_i [m/s], the law's
// diagnostics (e, E, q, V, unsaturated v, the meet law's relay to publish with the next
// sample), the mode and the law status.
// The step is core::build_view (the fallback rule of core/neighbours.hpp: a missing
// sample of an alive neighbour bridged by the prediction, which knows robot 0's
// reference profile when the config has one, silent predecessor -> hold + zero, silent
// follower -> tail, eq. 13; the meet law's relays from the samples) -> core::control_step
// (eqs. 9-13, 19, 20) -> core::saturate, in that order, so every user gets the same bits.
// A non-finite input gives status kNonFiniteInput and the law's zero output (counted).
// Errors: the constructor throws std::invalid_argument naming the field; step never throws.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "core/laws.hpp"
#include "core/neighbours.hpp"
#include "core/saturation.hpp"
#include "core/scenario.hpp"

namespace cefc::agent {

class NeighbourTracker;

/// Plain configuration of one robot's step; validate() once at the edge.
struct FollowerConfig {
  core::LawParams law;                          ///< baseline (eq. 19), coupled, adaptive (eq. 20)
  core::Limits limits;                          ///< saturation of the command
  core::FallbackPolicy fallback;                ///< silent-neighbour rule and prediction
  double period_s = 0.01;                       ///< one step/period [s] (the prediction's unit)
  core::Vec2 offset = core::Vec2::Zero();       ///< own link offset L_i, eq. (6) [m]
  bool has_follower = true;                     ///< false for the chain's last robot
  core::Vec2 offset_follower = core::Vec2::Zero();  ///< the follower's offset [m]
  int robot = 1;                                ///< own index i in 1..n (meet: 1 = leader)
  int chain_n = 0;                              ///< n, the chain's followers; 0 = unknown
                                                ///< (meet_delay needs it: its leader's gain)
  /// Robot 0's reference profile, for the prediction (core/neighbours.hpp); empty:
  /// unknown, the constant-velocity prediction.
  std::vector<core::ReferenceSegment> reference;
  /// Throws std::invalid_argument naming the field, the value and the allowed range.
  void validate() const;
  /// Robot i (1..n) of a scenario: its law, limits, fallback and formation offsets;
  /// period_s = the scenario's dt (a realtime loop sets its control period).
  static FollowerConfig from_scenario(const core::Scenario& sc, int i);
};

/// What one step returns.
struct FollowerOutput {
  core::Vec2 v_world = core::Vec2::Zero();  ///< command after saturation [m/s]
  core::LawOutput law;                      ///< e, E, q, V and the unsaturated v
  core::ViewMode mode = core::ViewMode::kNormal;
  core::LawStatus status = core::LawStatus::kOk;
};

class ChainFollower {
 public:
  /// Validates the config (throws std::invalid_argument).
  explicit ChainFollower(const FollowerConfig& config);

  /// One control step at step/period `now`; `follower` is nullptr for the last robot
  /// (or ignored when the config has none). Never throws.
  const FollowerOutput& step(const core::Vec2& p_self, const core::HeldSample& pred,
                             const core::HeldSample* follower, std::int64_t now) noexcept;
  /// The same with the tracker's held samples; the mode goes to tracker.note_mode.
  const FollowerOutput& step(const core::Vec2& p_self, NeighbourTracker& tracker,
                             std::int64_t now) noexcept;

  const FollowerOutput& last() const { return out_; }
  const FollowerConfig& config() const { return cfg_; }
  // Mode counters since construction.
  std::int64_t hold_steps() const { return hold_; }
  std::int64_t tail_steps() const { return tail_; }
  std::int64_t law_nonfinite() const { return nonfinite_; }

 private:
  FollowerConfig cfg_;
  FollowerOutput out_;
  core::RobotView view_;
  std::optional<core::ReferenceProfile> reference_;
  std::int64_t hold_ = 0, tail_ = 0, nonfinite_ = 0;
};

}  // namespace cefc::agent
