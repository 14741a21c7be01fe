# Issue 13's grid: MuZero and l^g + l^c on LunarLander-v3 (as gymnasium ships it, rewards unscaled),
# 3 seeds, 30,000 training steps, on the candidate the screens found (diagnosis.md): the
# `lunarlander` preset plus the keys below. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/lunarlander-grid.yaml --jobs 2 \
#       --out docs/results/lunarlander-solved
# Format: muzero_cli/experiments/paper-cartpole.yaml.
name: lunarlander-grid
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  # the held repeat (diagnosis.md, "replay and repeat"): 4x wider batches on 4x fewer, 4x longer
  # decisions, 0.1 training steps per environment step, the last 500 games
  batch_size: 256
  action_repeat: 4
  train_steps_per_env_step: 0.1
  replay_buffer_size: 500
  # value targets bootstrap from a target network (copied every 100 steps) over 10 steps instead
  # of the stored search values of 30 steps ahead (diagnosis.md, "target network")
  target_network_interval: 100
  td_steps: 10
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
