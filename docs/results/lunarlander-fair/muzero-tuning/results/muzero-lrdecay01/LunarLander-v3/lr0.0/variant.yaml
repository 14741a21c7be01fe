name: muzero-lrdecay01
label: MuZero (lr decay 0.1)
group: muzero-lrdecay01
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
  lr_decay_rate: 0.1
  lr_decay_steps: 30000
runs:
- seed: 1000
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-lrdecay01/LunarLander-v3/lr0.0/seed1000
  wall_s: 4403.45
  env_steps: 304256
  commit: 8a84b0d0217f7c823c948308b9c5f8f73080f1eb
- seed: 1001
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-lrdecay01/LunarLander-v3/lr0.0/seed1001
  wall_s: 2633.14
  env_steps: 303424
  commit: 8a84b0d0217f7c823c948308b9c5f8f73080f1eb
- seed: 1002
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-lrdecay01/LunarLander-v3/lr0.0/seed1002
  wall_s: 6156.2
  env_steps: 303424
  commit: 02a9da336af721d68d984419305c3372ff61e191
