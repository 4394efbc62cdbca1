// cefc_fleet_example: how a fleet manager embeds cefc's formation law as a library.
//
// The manager owns everything around the law: its configuration (a plain struct here,
// its own parameter server in a real fleet), the messages between robots (an in-memory
// bus here; DDS, ROS 2 or a radio link in a real fleet), each robot's localisation and
// drive (an ideal integrator here). Per robot it keeps one FollowerController, feeds it
// the neighbour samples and its own position, and applies the command it returns.
//
//   cefc_fleet_example [STEPS]     (default 8000 = the paper's 80 s at dt = 10 ms)
#include "deploy/fleet/embed_example.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "core/formation.hpp"
#include "core/reference.hpp"
#include "deploy/fleet/follower_controller.hpp"

namespace cefc::fleet::example {

void run_fleet(const core::Scenario& sc, std::int64_t steps,
               const std::function<void(const FleetStep&)>& on_step) {
  sc.validate();
  const int n = sc.n();
  const core::FormationChain chain(n, sc.formation);
  const core::ReferenceProfile reference(sc.reference);

  // 1. One controller per robot from a plain config.
  std::vector<FollowerController> robots;
  robots.reserve(static_cast<size_t>(n));
  for (int i = 1; i <= n; ++i) {
    FollowerConfig c;
    c.law = sc.law;
    c.limits = sc.limits;
    c.fallback = sc.fallback;
    c.offset = chain.offset(i);
    c.has_follower = i < n;
    if (c.has_follower) c.offset_follower = chain.offset(i + 1);
    robots.emplace_back(c);
  }

  FleetStep st;
  st.p.resize(static_cast<size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) st.p[i] = sc.robots[i].position();
  std::vector<core::Vec2> v_prev(static_cast<size_t>(n) + 1, core::Vec2::Zero());
  st.v = v_prev;
  for (std::int64_t k = 0; k < steps; ++k) {
    st.k = k;
    st.t = core::step_time(k, sc.dt);
    st.v[0] = reference.velocity(st.t);
    // 2. The manager's bus: every robot publishes (p_j(k), v_j(k-1)); each controller
    //    gets its neighbours' samples of this step.
    for (int i = 1; i <= n; ++i) {
      auto& r = robots[static_cast<size_t>(i - 1)];
      r.on_predecessor({st.p[i - 1], v_prev[i - 1], k, k});
      if (i < n) r.on_follower({st.p[i + 1], v_prev[i + 1], k, k});
    }
    // 3. Commands from the law; a real manager would also check cmd.status and mode.
    for (int i = 1; i <= n; ++i) {
      st.v[i] = robots[static_cast<size_t>(i - 1)].update(st.p[i], k).v_world;
    }
    on_step(st);
    // 4. The manager's drive stack: here the ideal plant, eq. (5).
    for (int i = 0; i <= n; ++i) st.p[i] += sc.dt * st.v[i];
    v_prev = st.v;
  }
}

}  // namespace cefc::fleet::example

#ifndef CEFC_FLEET_EXAMPLE_NO_MAIN
int main(int argc, char** argv) {
  try {
    std::int64_t steps = 8000;
    if (argc > 1) {
      char* end = nullptr;
      steps = std::strtoll(argv[1], &end, 10);
      if (end == argv[1] || *end != '\0' || steps < 1) {
        throw std::invalid_argument(std::string("STEPS = \"") + argv[1] + "\": must be an integer >= 1");
      }
    }
    const cefc::core::Scenario paper;  // the paper's scenario: a plain struct with defaults
    cefc::fleet::example::FleetStep last;
    cefc::fleet::example::run_fleet(paper, steps, [&](const auto& s) {
      if (s.k % 1000 == 0) {
        std::printf("t = %5.1f s", s.t);
        for (size_t i = 1; i < s.p.size(); ++i) {
          std::printf("  robot %zu (%.3f, %.3f) v (%.3f, %.3f)", i, s.p[i].x(), s.p[i].y(),
                      s.v[i].x(), s.v[i].y());
        }
        std::printf("\n");
      }
      last = s;
    });
    std::printf("after %lld steps: robot 1 at (%.4f, %.4f), reference at (%.4f, %.4f)\n",
                static_cast<long long>(steps), last.p[1].x(), last.p[1].y(), last.p[0].x(),
                last.p[0].y());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cefc_fleet_example: %s\n", e.what());
    return 2;
  }
}
#endif
