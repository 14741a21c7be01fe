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
  run_dir: docs/results/lunarlander-solved/grid-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 1918.69
  env_steps: 604288
  commit: f6de7108c3c96f38e43bced68e4731f91ceb5084
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 1918.94
  env_steps: 603744
  commit: f6de7108c3c96f38e43bced68e4731f91ceb5084
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 1922.6
  env_steps: 604032
  commit: f6de7108c3c96f38e43bced68e4731f91ceb5084
