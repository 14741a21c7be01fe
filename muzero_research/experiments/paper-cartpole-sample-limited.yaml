# CartPole-v1 with the data budget of the paper's reference code: it trained 1.5 steps per
# environment step with one self-play worker, so its 10,000 training steps saw about 6,700
# environment steps. `paper-cartpole` lets the 32 actor envs play freely (about 75 environment
# steps per training step, ~750,000 in a run), where every variant reaches CartPole's ceiling
# of 500. Here the rate limiter holds the paper's ratio and one env plays: MuZero, l^g, l^c and
# l^g + l^c x 5 seeds. Format: see paper-cartpole.yaml.
name: paper-cartpole-sample-limited
base: cartpole
seeds: 5
set:
  training_steps: 10000
  train_steps_per_env_step: 1.5
  num_envs: 1
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg
    label: l^g
    group: reconstruction
    weight: 1.0
    set: {reconstruction_weight: 1.0}
  - name: lc
    label: l^c
    group: consistency
    weight: 1.0
    set: {consistency_weight: 1.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
