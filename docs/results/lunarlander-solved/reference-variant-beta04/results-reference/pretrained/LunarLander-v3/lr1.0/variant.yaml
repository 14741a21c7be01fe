name: lg-lc-pre
label: l^g + l^c pre
group: pretrained
weight: '1.0'
env: LunarLander-v3
seeds:
- 0
- 1
- 2
protocol: reference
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
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/pretrained/LunarLander-v3/lr1.0/seed0
  wall_s: 1961.93
  env_steps: 353056
  commit: b70fefb40ceb54132fec81b330104b8abbafa8e4
- seed: 1
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/pretrained/LunarLander-v3/lr1.0/seed1
  wall_s: 2385.8
  env_steps: 352608
  commit: b70fefb40ceb54132fec81b330104b8abbafa8e4
- seed: 2
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/pretrained/LunarLander-v3/lr1.0/seed2
  wall_s: 2385.83
  env_steps: 352608
  commit: b70fefb40ceb54132fec81b330104b8abbafa8e4
