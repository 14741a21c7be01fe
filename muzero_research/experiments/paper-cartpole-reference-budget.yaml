# The paper's CartPole-v1 comparison at the data budget of its reference code: one self-play
# worker and 1.5 training steps per environment step, so 10,000 training steps see about 6,700
# environment steps (`paper-cartpole` lets 32 envs play freely: ~750,000). All 8 variants x 10
# seeds. Every run is evaluated two ways: today's greedy episodes (eval.csv, 4 episodes every
# 250 steps) and the reference code's test protocol (eval_reference.csv: one episode every 100
# steps, most-visited action, root noise on); `muzero experiment` reports each in its own
# results folder (results/ and results-reference/). Format: see paper-cartpole.yaml.
name: paper-cartpole-reference-budget
base: cartpole
seeds: 10
set:
  training_steps: 10000
  train_steps_per_env_step: 1.5
  num_envs: 1
  reference_eval_interval: 100
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: half-lg
    label: 1/2 l^g
    group: reconstruction
    weight: 0.5
    set: {reconstruction_weight: 0.5}
  - name: lg
    label: l^g
    group: reconstruction
    weight: 1.0
    set: {reconstruction_weight: 1.0}
  - name: half-lc
    label: 1/2 l^c
    group: consistency
    weight: 0.5
    set: {consistency_weight: 0.5}
  - name: lc
    label: l^c
    group: consistency
    weight: 1.0
    set: {consistency_weight: 1.0}
  - name: half-lg-half-lc
    label: 1/2 l^g + 1/2 l^c
    group: hybrid
    weight: 0.5
    set: {reconstruction_weight: 0.5, consistency_weight: 0.5}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
  - name: lg-lc-pre
    label: l^g + l^c pre
    group: pretrained
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0, pretrain_steps: 5000}
