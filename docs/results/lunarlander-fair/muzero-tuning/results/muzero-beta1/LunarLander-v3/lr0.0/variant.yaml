name: muzero-beta1
label: MuZero (priority_beta 1)
group: muzero-beta1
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
overrides:
  priority_beta: 1.0
runs:
- seed: 1000
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-beta1/LunarLander-v3/lr0.0/seed1000
  wall_s: 4395.76
  env_steps: 303168
  commit: 8a84b0d0217f7c823c948308b9c5f8f73080f1eb
- seed: 1001
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-beta1/LunarLander-v3/lr0.0/seed1001
  wall_s: 2613.37
  env_steps: 302944
  commit: 8a84b0d0217f7c823c948308b9c5f8f73080f1eb
- seed: 1002
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-beta1/LunarLander-v3/lr0.0/seed1002
  wall_s: 6079.6
  env_steps: 304032
  commit: 02a9da336af721d68d984419305c3372ff61e191
