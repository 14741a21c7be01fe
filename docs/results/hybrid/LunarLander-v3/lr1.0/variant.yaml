name: lg-lc
label: l^g + l^c
group: hybrid
weight: '1.0'
env: LunarLander-v3
seeds:
- 0
- 1
- 2
protocol: greedy
seeds_planned:
- 0
- 1
- 2
training_steps: 30000
pretrain_steps: 0
overrides:
  reconstruction_weight: 1.0
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 464.76
  env_steps: 1308672
  commit: null
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 533.5
  env_steps: 1444672
  commit: null
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 503.57
  env_steps: 1423616
  commit: null
