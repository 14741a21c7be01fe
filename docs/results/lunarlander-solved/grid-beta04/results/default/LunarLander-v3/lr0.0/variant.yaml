name: muzero
label: MuZero
group: default
weight: '0.0'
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
overrides: {}
runs:
- seed: 0
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed0
  wall_s: 1319.11
  env_steps: 303328
  commit: f6e87af07fc0eaa4d44714d2db7185a095ca282b
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed1
  wall_s: 1319.47
  env_steps: 302400
  commit: f6e87af07fc0eaa4d44714d2db7185a095ca282b
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed2
  wall_s: 1313.59
  env_steps: 302304
  commit: f6e87af07fc0eaa4d44714d2db7185a095ca282b
- seed: 3
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed3
  wall_s: 1629.98
  env_steps: 302592
  commit: 85e181bda9e262aa21b2e72d5749e760266b3548
- seed: 4
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed4
  wall_s: 1617.44
  env_steps: 302912
  commit: 85e181bda9e262aa21b2e72d5749e760266b3548
- seed: 5
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed5
  wall_s: 1627.97
  env_steps: 302944
  commit: 85e181bda9e262aa21b2e72d5749e760266b3548
