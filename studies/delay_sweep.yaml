# A one-axis study: formation time, leader IAE and the fraction converged against the
# one-way delay of every neighbour link, for three laws on the paper's scenario, with
# 5 % random loss and three seeds (the figures show the mean and a min-max band).
#
#   cefc study studies/delay_sweep.yaml --out results/delay_sweep [--figure-format png,svg]
#
# docs/reference/study.md has the file format and what the report and figures hold.
title: Formation time against the one-way delay (paper scenario, 5 % loss)
base: ../scenarios/paper.yaml
set: {time.duration: 60}
cases:
  - {name: baseline, set: {law.name: baseline}}
  - {name: coupled-q5, set: {law.name: coupled, law.q: 5}}
  - {name: adaptive-kd50, set: {law.name: adaptive, law.kd: 50}}
grid:
  netem.delay: ["", "delay 20ms", "delay 50ms", "delay 100ms", "delay 200ms", "delay 500ms"]
  netem.loss: ["loss 5%"]
  seed: [1, 2, 3]
