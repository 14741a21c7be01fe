name: lc
label: l^c
group: consistency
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
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/consistency/LunarLander-v3/lr1.0/seed0
  wall_s: 582.56
  env_steps: 877472
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/consistency/LunarLander-v3/lr1.0/seed1
  wall_s: 2172.85
  env_steps: 1156288
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/consistency/LunarLander-v3/lr1.0/seed2
  wall_s: 1669.09
  env_steps: 1057920
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
