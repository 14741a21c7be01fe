# Issue 13's grid on the `lunarlander` preset with the actor held to 20 decisions per training
# step instead of 10 (`train_steps_per_env_step: 0.05`: twice the fresh games for the same 30,000
# training steps; the screens lunarlander-ratio005-seed0/1/2 in ../../experiments/lunarlander-screen/
# are the same l^g + l^c configs, run once before). MuZero and l^g + l^c on LunarLander-v3 as
# gymnasium ships it, rewards unscaled, 3 seeds, 30,000 training steps. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-ratio005/grid.yaml \
#       --jobs 3 --out docs/results/lunarlander-solved/grid-ratio005
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-ratio005
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  train_steps_per_env_step: 0.05
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
