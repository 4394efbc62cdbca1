// In-process simulation of a whole chain with the discrete semantics of the README
// ("Discrete semantics"), which the distributed lockstep reproduces bit for bit:
//
//   step k, t_k = k dt, all velocities of step -1 are 0:
//   1. e_i(k) from positions p(k) (eq. 7); adaptive: q_i(k) = k_d |e_{i+1}(k)|
//   2. delayed reading: robot i uses its neighbours' applied velocities of step k-1
//      (robot 0's included) and their current positions; exact reading: the chain
//      solved at step k with v_0 = reference(t_k) (chain_solver.hpp)
//   3. saturate, giving the applied v_i(k)
//   4. p_i(k+1) = p_i(k) + dt v_i(k) (ideal plant, eq. 5; or the swerve plant);
//      robot 0 moves with reference(t_k)
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "agent/follower.hpp"
#include "core/chain_solver.hpp"
#include "core/metrics.hpp"
#include "core/neighbours.hpp"
#include "core/scenario.hpp"

namespace cefc::sim {

using core::LawOutput;
using core::Pose2;
using core::Vec2;

/// One step of the whole chain as the trajectory writer sees it. Index i = 0..n;
/// robot 0's law output is zero and its velocity is the reference.
struct StepView {
  std::int64_t k = 0;
  double t = 0.0;
  int n = 0;
  const Pose2* poses = nullptr;       ///< p_i(k)
  const Vec2* v_applied = nullptr;    ///< v_i(k) after saturation (world) [m/s]
  const LawOutput* law = nullptr;     ///< e, E, q of step k
};

/// Receives the recorded steps (every `record_every`-th step).
class StepSink {
 public:
  virtual ~StepSink() = default;
  virtual void on_step(const StepView& step) = 0;
};

/// Delivers neighbour state between robots: the sample-level network. Robot `from`
/// publishes (p_from(k), v_from(k-1)) at step k; the network returns the sample robot
/// `to` holds at step k (the newest delivered so far, with the step it arrived at).
/// Without one, every sample arrives in the step it was published.
class SampleNetwork {
 public:
  virtual ~SampleNetwork() = default;
  /// Called once per step for each directed link between neighbours, in the order
  /// i = 1..n: (i-1 -> i), then (i+1 -> i) when i < n.
  virtual core::HeldSample deliver(int from, int to, std::int64_t k,
                                   const core::HeldSample& published) = 0;
};

struct RunResult {
  core::Metrics metrics;
  std::int64_t steps = 0;
  std::int64_t nonfinite_steps = 0;  ///< law calls that rejected their input
  std::int64_t hold_steps = 0;       ///< robot-steps spent holding (predecessor silent)
  std::int64_t tail_steps = 0;       ///< robot-steps acting as tail (follower silent)
  bool interrupted = false;          ///< stopped early by request_stop()
};

class Simulator {
 public:
  /// Validates the scenario (throws std::invalid_argument).
  explicit Simulator(const core::Scenario& scenario);

  /// Runs the whole scenario from its initial state. `sink` gets the recorded steps
  /// (none when record_every = 0); `network` (optional) delays and drops samples in
  /// the delayed reading. The sink sees each robot's own e (from the samples it holds);
  /// the metrics are always taken on the true errors (core::with_true_error).
  RunResult run(StepSink* sink = nullptr, SampleNetwork* network = nullptr);

  const core::Scenario& scenario() const { return sc_; }

  /// Asks this simulator's running run() to stop after the current step (from its sink
  /// or another thread; an atomic flag that run() clears when it starts). A signal
  /// stop is the caller's (runtime/stop_signal.hpp), e.g. from its sink.
  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }

  /// The delayed reading with the ideal plant and no network runs on a vectorised
  /// structure-of-arrays kernel (delayed_kernel.hpp) that is bit-identical to the
  /// per-robot path (agent::Follower, as every other user of the step). kAuto uses it from kFastPathMinRobots robots on
  /// (below, its per-step overhead makes it slower than the per-robot loop); kAlways and
  /// kNever force one path (tests compare the two; benchmarks measure both).
  enum class FastPath : std::uint8_t { kAuto, kAlways, kNever };
  static constexpr int kFastPathMinRobots = 6;
  void set_fast_path(FastPath mode) { fast_path_ = mode; }

 private:
  void sync_poses();
  // The delayed reading, robot by robot through agent::Follower (net: optional).
  void step_followers(std::int64_t k, SampleNetwork* net);
  void step_exact(std::int64_t k, core::MetricsAccumulator& metrics);
  void integrate(std::int64_t k);
  bool fast_path_applies(const SampleNetwork* network) const;
  void run_fast(StepSink* sink, core::MetricsAccumulator& metrics, std::int64_t& k);
  void record_fast(std::int64_t k, double t, StepSink& sink);

  core::Scenario sc_;
  core::FormationChain chain_;
  core::ReferenceProfile ref_;
  core::ChainSolver solver_;
  int n_;
  std::vector<Pose2> pose_;
  std::vector<Vec2> p_;           // positions of step k (the ideal plant's state)
  std::vector<Vec2> v_prev_;      // applied velocities of step k-1
  std::vector<Vec2> v_;           // applied velocities of step k
  std::vector<LawOutput> out_;
  std::vector<core::Relay> relay_prev_;  // the meet law's relays of step k-1
  std::vector<LawOutput> truth_;  // out_ with the true e, for the metrics (networked runs)
  std::vector<core::SwerveState> swerve_;
  std::vector<core::HeldSample> held_;  // [2i]: i's predecessor sample, [2i+1]: follower's
  std::deque<agent::Follower> followers_;  // robot i at [i - 1] (not movable: a deque)
  RunResult result_;
  FastPath fast_path_ = FastPath::kAuto;
  std::atomic<bool> stop_{false};
  // The fast path's state: p(k) and p(k+1), applied v(k-1) and v(k), offsets, V_i, and
  // the law diagnostics of recorded steps; each indexed 0..n.
  struct SoaState {
    std::vector<double> px, py, pxn, pyn, vxp, vyp, vx, vy, ox, oy, V;
    std::vector<double> ex, ey, Ex, Ey, q, vux, vuy;
  } soa_;
};

/// Convenience: Simulator(scenario).run(sink).
RunResult simulate(const core::Scenario& scenario, StepSink* sink = nullptr);

}  // namespace cefc::sim
