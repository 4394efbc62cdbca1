# Six robots after robot 0, with a different link offset (L [m], psi [rad]) for each
# follower: a staggered echelon. Otherwise the paper's scenario (per-axis saturation
# at 1 m/s, dt = 0.01 s), robots starting on the paper's 4 m spacing behind the leader,
# but coupled q = 1: with the paper's q = 5 this chain does not converge in 100 s
# (delayed reading, with or without saturation; `--set law.q=5` shows it), while
# q = 1 forms in about 25 s with either reading.
robots:
  - [0, 0, 0]        # robot 0, the reference
  - [-4, 2, 0]       # leader (robot 1)
  - [-8, 2, 0]
  - [-12, 2, 0]
  - [-16, 2, 0]
  - [-20, 2, 0]
  - [-24, 2, 0]
formation:           # links of robots 2..6, seen from their predecessor
  - {L: 1.0, psi: 1.5707963267948966}    # robot 2: 1 m to the left of robot 1
  - {L: 1.5, psi: 3.141592653589793}     # robot 3: 1.5 m behind robot 2
  - {L: 1.0, psi: -2.356194490192345}    # robot 4: 1 m back-right (-135 deg)
  - {L: 2.0, psi: 3.141592653589793}     # robot 5: 2 m behind robot 4
  - {L: 1.2, psi: 2.0943951023931953}    # robot 6: 1.2 m back-left (120 deg)
reference: [{until: 20, v: [0.3, 0.0]}, {until: 40, v: [0.0, 0.3]}, {v: [0.3, 0.0]}]
law: {name: coupled, q: 1.0, k: 1.0}
reading: delayed
limits: {v_max: 1.0, saturation: per_axis}
time: {dt: 0.01, duration: 100.0}
metrics: {threshold: 0.05}
record: {every: 5}
