name: muzero
label: MuZero
group: default
weight: '0.0'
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
overrides: {}
runs:
- seed: 0
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/default/LunarLander-v3/lr0.0/seed0
  wall_s: 2371.15
  env_steps: 302816
  commit: ed5419c641e510fee39146843c5850f1dbb6ddd8
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/default/LunarLander-v3/lr0.0/seed1
  wall_s: 2390.85
  env_steps: 304896
  commit: ed5419c641e510fee39146843c5850f1dbb6ddd8
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/default/LunarLander-v3/lr0.0/seed2
  wall_s: 2385.05
  env_steps: 303232
  commit: ed5419c641e510fee39146843c5850f1dbb6ddd8
