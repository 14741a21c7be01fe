name: lg-lc
label: l^g + l^c
group: hybrid
weight: '1.0'
env: LunarLander-v3
seeds:
- 0
- 1
- 2
- 3
- 4
- 5
protocol: greedy
seeds_planned:
- 0
- 1
- 2
- 3
- 4
- 5
training_steps: 30000
pretrain_steps: 0
overrides:
  reconstruction_weight: 1.0
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 5366.39
  env_steps: 303424
  commit: 6f85a1c00374f8fc86fae346f227298e4d642942
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 5351.66
  env_steps: 303264
  commit: 6f85a1c00374f8fc86fae346f227298e4d642942
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 5363.55
  env_steps: 304160
  commit: 6f85a1c00374f8fc86fae346f227298e4d642942
- seed: 3
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed3
  wall_s: 1307.37
  env_steps: 303936
  commit: f6e87af07fc0eaa4d44714d2db7185a095ca282b+uncommitted
- seed: 4
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed4
  wall_s: 1318.7
  env_steps: 303040
  commit: f6e87af07fc0eaa4d44714d2db7185a095ca282b+uncommitted
- seed: 5
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed5
  wall_s: 1299.43
  env_steps: 303136
  commit: f6e87af07fc0eaa4d44714d2db7185a095ca282b+uncommitted
