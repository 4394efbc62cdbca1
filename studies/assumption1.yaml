# Does Assumption 1 ("near real-time communication can be ensured") matter?
# Every directed neighbour link gets the same netem impairment: a fixed one-way delay
# (0-500 ms) and a loss model (0-50 % random, or bursty Gilbert-Elliott), for each law
# on the paper's scenario and on the 6-robot chain. Results: docs/assumption1.md.
#
#   cefc study studies/assumption1.yaml --out results/assumption1
#
# The neighbour fallback is the default one (docs/fallback.md): missing samples of an
# alive neighbour are bridged by the prediction for up to 50 periods; a neighbour is
# silent only when gone (no heartbeat for 10 periods: the sample-level model cuts the
# heartbeat only with loss 100%) or after 50 periods without a sample.
base: ../scenarios/paper.yaml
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
