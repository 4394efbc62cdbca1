#include "sim/simulator.hpp"

#include <atomic>

#include "core/plant_step.hpp"
#include "core/saturation.hpp"
#include "sim/delayed_kernel.hpp"

namespace cefc::sim {
Simulator::Simulator(const core::Scenario& scenario)
    : sc_((scenario.validate(), scenario)),
      chain_(scenario.n(), scenario.formation),
      ref_(scenario.reference),
      solver_(scenario.n()),
      n_(scenario.n()) {}

RunResult simulate(const core::Scenario& scenario, StepSink* sink) {
  return Simulator(scenario).run(sink);
}

void Simulator::step_followers(std::int64_t k, SampleNetwork* net) {
  // Robot i uses its neighbours' applied velocities of step k-1 and their positions of
  // step k (README, discrete semantics, step 2, delayed reading): each robot's step is
  // the agent's (agent::Follower, the class the daemons and embeddings run) on the samples it holds, which a network may
  // delay or drop; without one each sample arrives in the step it was published.
  const auto& off = chain_.offsets();
  for (int i = 1; i <= n_; ++i) {
    const core::HeldSample pub_pred{p_[i - 1], v_prev_[i - 1], k, k, -1, relay_prev_[i - 1]};
    held_[2 * i] = net != nullptr ? net->deliver(i - 1, i, k, pub_pred) : pub_pred;
    const core::HeldSample* follower = nullptr;
    if (i < n_) {
      const core::HeldSample pub_f{p_[i + 1], v_prev_[i + 1], k, k, -1, relay_prev_[i + 1]};
      held_[2 * i + 1] = net != nullptr ? net->deliver(i + 1, i, k, pub_f) : pub_f;
      follower = &held_[2 * i + 1];
    }
    const agent::FollowerOutput& r =
        followers_[static_cast<size_t>(i - 1)].step(p_[i], held_[2 * i], follower, k);
    if (r.mode == core::ViewMode::kHold) ++result_.hold_steps;
    if (r.mode == core::ViewMode::kTail) ++result_.tail_steps;
    if (r.status != core::LawStatus::kOk) ++result_.nonfinite_steps;
    out_[i] = r.law;
    v_[i] = r.v_world;
    // The robots' e is from the samples they hold: the metrics take the true one.
    if (net != nullptr) truth_[i] = core::with_true_error(out_[i], p_[i - 1], off[i], p_[i]);
  }
  for (int i = 1; i <= n_; ++i) relay_prev_[i] = out_[i].relay;  // published with s_i(k+1)
}

void Simulator::step_exact(std::int64_t k, core::MetricsAccumulator& metrics) {
  if (solver_.solve(sc_.law, p_.data(), chain_.offsets().data(), v_[0], out_.data()) !=
      core::LawStatus::kOk) {
    ++result_.nonfinite_steps;
  }
  const core::Limits lim = sc_.limits;
  for (int i = 1; i <= n_; ++i) v_[i] = core::saturate(out_[i].v, lim);
  metrics.add(k, out_.data());
}

void Simulator::integrate(std::int64_t /*k*/) {
  const double dt = sc_.dt;
  // core/plant_step.hpp. With the ideal plant the positions p_ are the state (theta stays
  // as given); pose_ is synced for the sink.
  for (int i = 0; i <= n_; ++i) {
    core::integrate_robot(i == 0 ? core::PlantKind::kIdeal : sc_.plant, sc_.swerve, v_[i], dt,
                          p_[i], swerve_[i]);
  }
}

void Simulator::sync_poses() {
  for (int i = 0; i <= n_; ++i) {
    if (sc_.plant == core::PlantKind::kSwerve && i > 0) {
      pose_[i] = swerve_[i].pose;
    } else {
      pose_[i].x = p_[i].x();
      pose_[i].y = p_[i].y();
    }
  }
}

bool Simulator::fast_path_applies(const SampleNetwork* network) const {
  if (fast_path_ == FastPath::kNever || network != nullptr ||
      sc_.reading != core::Reading::kDelayed || sc_.plant != core::PlantKind::kIdeal ||
      core::relays(sc_.law.kind)) {  // the meet laws relay: per-robot path only
    return false;
  }
  return fast_path_ == FastPath::kAlways || n_ >= kFastPathMinRobots;
}

void Simulator::record_fast(std::int64_t k, double t, StepSink& sink) {
  // The sink's rows from the SoA state: p(k), the applied v(k) and the law outputs the
  // storing kernel wrote (out_[0] stays zero; theta stays as given with the ideal plant).
  const SoaState& s = soa_;
  for (int i = 0; i <= n_; ++i) {
    pose_[i].x = s.px[i];
    pose_[i].y = s.py[i];
    v_[i] = Vec2(s.vx[i], s.vy[i]);
  }
  for (int i = 1; i <= n_; ++i) {
    LawOutput& o = out_[i];
    o.v = Vec2(s.vux[i], s.vuy[i]);
    o.e = Vec2(s.ex[i], s.ey[i]);
    o.E = Vec2(s.Ex[i], s.Ey[i]);
    o.q = s.q[i];
    o.V = s.V[i];
  }
  sink.on_step(StepView{k, t, n_, pose_.data(), v_.data(), out_.data()});
}

void Simulator::run_fast(StepSink* sink, core::MetricsAccumulator& metrics, std::int64_t& k) {
  const size_t m = static_cast<size_t>(n_) + 1;
  SoaState& s = soa_;
  for (auto* a : {&s.px, &s.py, &s.pxn, &s.pyn, &s.vxp, &s.vyp, &s.vx, &s.vy, &s.ox, &s.oy,
                  &s.V, &s.ex, &s.ey, &s.Ex, &s.Ey, &s.q, &s.vux, &s.vuy}) {
    a->assign(m, 0.0);  // all velocities of step -1 are 0
  }
  const auto& off = chain_.offsets();
  for (size_t i = 0; i < m; ++i) {
    s.px[i] = p_[i].x();
    s.py[i] = p_[i].y();
    s.ox[i] = off[i].x();
    s.oy[i] = off[i].y();
  }
  const detail::DelayedParams par =
      detail::delayed_params(sc_.law, sc_.limits, sc_.dt, metrics.threshold2());
  const auto kernel = detail::delayed_kernel(sc_.law.kind, sc_.limits.saturation, false);
  const auto kernel_store = detail::delayed_kernel(sc_.law.kind, sc_.limits.saturation, true);
  const double dt = sc_.dt;
  const std::int64_t steps = sc_.steps();
  const int every = sc_.record_every;
  const bool recording = sink != nullptr && every > 0;
  for (; k < steps; ++k) {
    if (stop_.load(std::memory_order_relaxed)) {
      result_.interrupted = true;
      break;
    }
    const double t = core::step_time(k, dt);
    const Vec2 v0 = ref_.velocity(t);
    s.vx[0] = v0.x();
    s.vy[0] = v0.y();
    const bool record = recording && k % every == 0;
    const detail::DelayedArrays a{s.px.data(),  s.py.data(),  s.vxp.data(),  s.vyp.data(),
                                  s.ox.data(),  s.oy.data(),  s.pxn.data(),  s.pyn.data(),
                                  s.vx.data(),  s.vy.data(),  metrics.max2_data(),
                                  metrics.final2_data(),      s.V.data(),   s.ex.data(),
                                  s.ey.data(),  s.Ex.data(),  s.Ey.data(),  s.q.data(),
                                  s.vux.data(), s.vuy.data()};
    metrics.begin_step();
    const detail::DelayedTotals tot = (record ? kernel_store : kernel)(a, par, n_);
    result_.nonfinite_steps += tot.nonfinite;
    metrics.set_step_sums(tot.V, tot.violation);
    metrics.end_step(k);
    if (record) record_fast(k, t, *sink);
    s.pxn[0] = s.px[0] + dt * s.vx[0];  // robot 0, as integrate()
    s.pyn[0] = s.py[0] + dt * s.vy[0];
    std::swap(s.px, s.pxn);
    std::swap(s.py, s.pyn);
    std::swap(s.vxp, s.vx);
    std::swap(s.vyp, s.vy);
  }
  for (size_t i = 0; i < m; ++i) {  // the AoS state as the per-robot path leaves it
    p_[i] = Vec2(s.px[i], s.py[i]);
    v_prev_[i] = Vec2(s.vxp[i], s.vyp[i]);
  }
}

RunResult Simulator::run(StepSink* sink, SampleNetwork* network) {
  stop_.store(false, std::memory_order_relaxed);
  const size_t m = static_cast<size_t>(n_) + 1;
  pose_ = sc_.robots;
  p_.resize(m);
  for (size_t i = 0; i < m; ++i) p_[i] = pose_[i].position();
  v_prev_.assign(m, Vec2::Zero());  // all velocities of step -1 are 0
  v_.assign(m, Vec2::Zero());
  out_.assign(m, LawOutput{});
  truth_.assign(m, LawOutput{});
  relay_prev_.assign(m, core::Relay{});
  swerve_.assign(m, core::SwerveState{});
  for (size_t i = 0; i < m; ++i) swerve_[i].pose = pose_[i];
  held_.assign(2 * m, core::HeldSample{});
  followers_.clear();
  if (sc_.reading == core::Reading::kDelayed) {
    for (int i = 1; i <= n_; ++i) {
      agent::Follower& f = followers_.emplace_back();
      f.configure(agent::FollowerSetup::from_scenario(sc_, i));
      f.activate(0.0);  // stepped by index below (Follower::step)
    }
  }
  result_ = RunResult{};
  core::MetricsAccumulator metrics(n_, sc_.dt, sc_.threshold);

  const std::int64_t steps = sc_.steps();
  const int every = sc_.record_every;
  std::int64_t k = 0;
  if (fast_path_applies(network)) run_fast(sink, metrics, k);
  for (; k < steps && !result_.interrupted; ++k) {
    if (stop_.load(std::memory_order_relaxed)) {
      result_.interrupted = true;
      break;
    }
    const double t = core::step_time(k, sc_.dt);
    v_[0] = ref_.velocity(t);
    if (sc_.reading == core::Reading::kExact) {
      step_exact(k, metrics);
    } else {
      step_followers(k, network);  // without a network: the reference of run_fast's kernel
      metrics.add(k, network != nullptr ? truth_.data() : out_.data());
    }
    if (sink != nullptr && every > 0 && k % every == 0) {
      sync_poses();
      sink->on_step(StepView{k, t, n_, pose_.data(), v_.data(), out_.data()});
    }
    integrate(k);
    std::swap(v_prev_, v_);
  }
  result_.steps = k;
  result_.metrics = metrics.finish();
  if (result_.nonfinite_steps > 0) {  // the law zeroes bad outputs: do not call that converged
    result_.metrics.finite = false;
    result_.metrics.converged = false;
  }
  return result_;
}

}  // namespace cefc::sim
