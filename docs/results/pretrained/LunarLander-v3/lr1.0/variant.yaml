name: lg-lc-pre
label: l^g + l^c pre
group: pretrained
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
pretrain_steps: 5000
overrides:
  reconstruction_weight: 1.0
  consistency_weight: 1.0
  pretrain_steps: 5000
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/pretrained/LunarLander-v3/lr1.0/seed0
  wall_s: 747.33
  env_steps: 1140096
  commit: 270d267163896965b9efc2d534ef5a3f986d9a99
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/pretrained/LunarLander-v3/lr1.0/seed1
  wall_s: 2749.07
  env_steps: 1470080
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/pretrained/LunarLander-v3/lr1.0/seed2
  wall_s: 2088.6
  env_steps: 1434592
  commit: 6bef204af8924e9477746bb1921289f3b21df68e
