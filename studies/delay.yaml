# Long chains under delay (issue 20, docs/stability.md "Long chains under delay"): the
# baseline, the meet law and the delay-compensated meet_delay law (k = 1 and 2) at n = 20 and 50 on
# seven geometries (link spacing and angle, the leader's offset and the chain's start)
# and two reference profiles, without a network and with every directed link impaired
# alike: 20 ms, 20 +- 10 ms, 50 +- 10 ms one-way delay, and 30 % random loss on top of
# 20 ms. k = 1, dt = 0.01 s, per-axis saturation 1 m/s, threshold 0.05 m, run length
# 6 n + 150 s.
#
#   cefc study studies/delay.yaml --out results/delay --jobs 2
#   /usr/bin/python3 studies/delay_table.py results/delay/runs.csv   # the tables of docs/stability.md
#
# The closed-loop tests (tests/sim/delay_test.cpp) use the paper's spacing and profile
# only; every other geometry and the second profile here are beyond them.
base: ../scenarios/paper.yaml
set:
  record.every: 0
cases:
  chain:
    - {name: n20, set: {chain.n: 20, time.duration: 270}}
    - {name: n50, set: {chain.n: 50, time.duration: 450}}
  geometry:
    # the paper's spacing: robot i at (-4 i, 2), links 1 m to the left (psi = 90 deg)
    - {name: paper, set: {chain.spacing: 1, chain.psi: 1.5707963267948966, chain.leader: [-4, 2], chain.step: [-4, 0]}}
    # 2 m links straight behind (a column), robots 3 m apart
    - {name: column, set: {chain.spacing: 2, chain.psi: 3.141592653589793, chain.leader: [-3, 0], chain.step: [-3, 0]}}
    # 1.5 m links at 135 deg (an echelon back-left), robots on a diagonal
    - {name: echelon, set: {chain.spacing: 1.5, chain.psi: 2.356194490192345, chain.leader: [-2, -2], chain.step: [-2, 2]}}
    # 0.5 m links at -60 deg, the chain starting far off to the side of robot 0
    - {name: offset, set: {chain.spacing: 0.5, chain.psi: -1.0471975511965976, chain.leader: [6, -12], chain.step: [-1, -3]}}
    # 3 m links at 45 deg from a chain that starts ahead of robot 0, stretched backwards
    - {name: ahead, set: {chain.spacing: 3, chain.psi: 0.7853981633974483, chain.leader: [5, 1], chain.step: [2, -1]}}
    # 2.5 m links at 30 deg, the chain starting on a line down and back from (-8, 8)
    - {name: wide, set: {chain.spacing: 2.5, chain.psi: 0.5235987755982988, chain.leader: [-8, 8], chain.step: [-1, -5]}}
    # 1 m links at -90 deg (to the right), robots starting 4 m below one another
    - {name: right, set: {chain.spacing: 1, chain.psi: -1.5707963267948966, chain.leader: [0, -3], chain.step: [0, -4]}}
  reference:
    # the paper's: 0.3 m/s east, north from 20 s, east again from 40 s
    - {name: paper}
    # diagonal, then a reversal and a second turn: (0.2, -0.2), (-0.1, 0.25) from 30 s, (0.25, 0.1) from 70 s
    - {name: zigzag, set: {reference: [{until: 30, v: [0.2, -0.2]}, {until: 70, v: [-0.1, 0.25]}, {v: [0.25, 0.1]}]}}
  law:
    - {name: baseline, set: {law.name: baseline}}
    - {name: meet, set: {law.name: meet}}
    - {name: meet_delay, set: {law.name: meet_delay}}
    # the same at k = 2 (docs/stability.md, "The gain"; the default is k = 1)
    - {name: meet_delay_k2, set: {law.name: meet_delay, law.k: 2}}
grid:
  netem.delay: ["", "delay 20ms", "delay 20ms 10ms", "delay 50ms 10ms", "delay 20ms loss 30%"]
