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
  run_dir: docs/results/lunarlander-solved/grid-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 5356.78
  env_steps: 303296
  commit: 6f85a1c00374f8fc86fae346f227298e4d642942
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 5366.62
  env_steps: 303488
  commit: 6f85a1c00374f8fc86fae346f227298e4d642942
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 5340.95
  env_steps: 303328
  commit: 6f85a1c00374f8fc86fae346f227298e4d642942
