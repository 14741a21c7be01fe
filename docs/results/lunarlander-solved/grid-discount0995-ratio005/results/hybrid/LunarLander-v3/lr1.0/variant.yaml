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
  run_dir: docs/results/lunarlander-solved/grid-discount0995-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 2895.4
  env_steps: 605024
  commit: 808a6eeca42853944cebb6565e33ca1c88d4d435
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount0995-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 2864.24
  env_steps: 604448
  commit: 808a6eeca42853944cebb6565e33ca1c88d4d435
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount0995-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 2883.82
  env_steps: 604512
  commit: 808a6eeca42853944cebb6565e33ca1c88d4d435
