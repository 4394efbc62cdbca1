# Where does each meet law converge over chain length x one-way delay (docs/stability.md,
# "The measured map")? The paper's spacing (robot i at (-4 i, 2), L = 1, psi = 90 deg) and
# reference profile, k = 1, dt = 0.01 s, per-axis saturation 1 m/s, threshold 0.05 m,
# run length 6 n + 150 s, the same delay on every directed link. Laws: meet (beta = 1),
# meet_delay (its schedule, the default) and meet_delay with the schedule off and the
# meet law's fixed beta = 1, whose predicted boundary k (n - 1)(d + dt) = 3.68 the plot
# draws over the measured map.
#
#   cefc study studies/delay_map.yaml --out results/delay_map --jobs 2
#   /usr/bin/python3 studies/plot_delay_map.py results/delay_map/runs.csv docs/figures/stability
base: ../scenarios/paper.yaml
set:
  record.every: 0
  chain.spacing: 1
  chain.psi: 1.5707963267948966
  chain.leader: [-4, 2]
  chain.step: [-4, 0]
cases:
  chain:
    - {name: n5, set: {chain.n: 5, time.duration: 180}}
    - {name: n10, set: {chain.n: 10, time.duration: 210}}
    - {name: n20, set: {chain.n: 20, time.duration: 270}}
    - {name: n35, set: {chain.n: 35, time.duration: 360}}
    - {name: n50, set: {chain.n: 50, time.duration: 450}}
    - {name: n70, set: {chain.n: 70, time.duration: 570}}
    - {name: n100, set: {chain.n: 100, time.duration: 750}}
  law:
    - {name: meet, set: {law.name: meet}}
    - {name: meet_delay, set: {law.name: meet_delay}}
    - {name: meet_delay-fixed, set: {law.name: meet_delay, law.schedule: none, law.beta: 1}}
grid:
  netem.delay: ["", "delay 20ms", "delay 50ms", "delay 100ms", "delay 200ms", "delay 350ms", "delay 500ms"]
