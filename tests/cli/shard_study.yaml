# The study of tests/cli/study_shard_test.sh and tests/deploy/slurm_study_test.sh: 24
# runs of 5 s on the paper's scenario (2 laws x 3 delays x 2 losses x 2 seeds).
base: ../../scenarios/paper.yaml
set: {time.duration: 5}
cases:
  law:
    - {name: baseline, set: {law.name: baseline}}
    - {name: coupled, set: {law.name: coupled, law.q: 5}}
grid:
  netem.delay: ["", "delay 20ms", "delay 50ms"]
  netem.loss: ["", "loss 10%"]
  seed: [1, 2]
