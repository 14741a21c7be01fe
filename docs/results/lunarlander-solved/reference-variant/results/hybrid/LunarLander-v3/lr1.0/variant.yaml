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
  run_dir: docs/results/lunarlander-solved/reference-variant/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 3288.09
  env_steps: 303488
  commit: 947642bd79a28d5ab811382d9b0716bd83de0ff1
- seed: 1
  run_dir: docs/results/lunarlander-solved/reference-variant/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 3216.76
  env_steps: 302432
  commit: 947642bd79a28d5ab811382d9b0716bd83de0ff1
- seed: 2
  run_dir: docs/results/lunarlander-solved/reference-variant/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 2865.62
  env_steps: 302368
  commit: 53f633b92f63f4811631caa66b31a75a6c60ee4f
