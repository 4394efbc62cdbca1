# Does Assumption 1 ("near real-time communication can be ensured") matter?
# Every directed neighbour link gets the same netem impairment: a fixed one-way delay
# (0-500 ms) and a loss model (0-50 % random, or bursty Gilbert-Elliott), for each law
# on the paper's scenario and on the 6-robot chain. Results: docs/assumption1.md.
#
#   cefc study studies/assumption1.yaml --out results/assumption1
#
# fallback.silent_after = 100 periods (1 s at dt = 10 ms): a neighbour counts as silent
# only after 1 s without a *new* sample arriving. `received` is the arrival step, so a
# constant delay alone never makes a neighbour silent once its first sample is in (only
# the first ceil(d/dt) steps, before anything arrived, are spent holding); what does is
# a run of losses. With the default of 3 periods, 50 % random loss would declare the
# follower gone in 1/16 of the steps (4 losses in a row) and flip the law between
# coupled and tail (baseline) all the time; 100 periods keeps the fallback for a
# neighbour that is really gone (0.5^101 per step at 50 % loss) and measures the laws
# on stale data, which is the question here.
base: ../scenarios/paper.yaml
set:
  fallback.silent_after: 100
cases:
  scenario:
    - {name: paper}
    - {name: chain6, base: ../scenarios/chain6.yaml}
  law:
    - {name: baseline, set: {law.name: baseline}}
    - {name: coupled-q1, set: {law.name: coupled, law.q: 1}}
    - {name: coupled-q5, set: {law.name: coupled, law.q: 5}}
    - {name: adaptive-kd50, set: {law.name: adaptive, law.kd: 50}}
grid:
  netem.delay: ["", "delay 20ms", "delay 50ms", "delay 100ms", "delay 200ms", "delay 500ms"]
  netem.loss: ["", "loss 5%", "loss 10%", "loss 20%", "loss 50%", "loss gemodel 5% 20%"]
  seed: [1, 2, 3]
