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
protocol: greedy
seeds_planned:
- 0
- 1
- 2
- 3
- 4
training_steps: 30000
pretrain_steps: 0
overrides: {}
runs:
- seed: 0
  run_dir: docs/results/lunarlander-reference-budget-v3/runs/default/LunarLander-v3/lr0.0/seed0
  wall_s: 1532.14
  env_steps: 60134
  commit: 2401c2373145710ec43a4e42c5df61cf8b06b1d4
- seed: 1
  run_dir: docs/results/lunarlander-reference-budget-v3/runs/default/LunarLander-v3/lr0.0/seed1
  wall_s: 1620.24
  env_steps: 60016
  commit: 2401c2373145710ec43a4e42c5df61cf8b06b1d4
- seed: 2
  run_dir: docs/results/lunarlander-reference-budget-v3/runs/default/LunarLander-v3/lr0.0/seed2
  wall_s: 1405.9
  env_steps: 60023
  commit: 2401c2373145710ec43a4e42c5df61cf8b06b1d4
- seed: 3
  run_dir: docs/results/lunarlander-reference-budget-v3/runs/default/LunarLander-v3/lr0.0/seed3
  wall_s: 1661.99
  env_steps: 59903
  commit: 2401c2373145710ec43a4e42c5df61cf8b06b1d4
- seed: 4
  run_dir: docs/results/lunarlander-reference-budget-v3/runs/default/LunarLander-v3/lr0.0/seed4
  wall_s: 570.3
  env_steps: 59880
  commit: 2401c2373145710ec43a4e42c5df61cf8b06b1d4
