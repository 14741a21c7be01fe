name: muzero-preset
label: MuZero (preset)
group: muzero-preset
weight: '0.0'
env: LunarLander-v3
seeds:
- 1000
- 1001
- 1002
protocol: greedy
seeds_planned:
- 1000
- 1001
- 1002
training_steps: 30000
pretrain_steps: 0
overrides: {}
runs:
- seed: 1000
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-preset/LunarLander-v3/lr0.0/seed1000
  wall_s: 4374.61
  env_steps: 302048
  commit: 8a84b0d0217f7c823c948308b9c5f8f73080f1eb
- seed: 1001
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-preset/LunarLander-v3/lr0.0/seed1001
  wall_s: 2647.53
  env_steps: 303264
  commit: 8a84b0d0217f7c823c948308b9c5f8f73080f1eb
- seed: 1002
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-preset/LunarLander-v3/lr0.0/seed1002
  wall_s: 6144.02
  env_steps: 303520
  commit: 02a9da336af721d68d984419305c3372ff61e191
