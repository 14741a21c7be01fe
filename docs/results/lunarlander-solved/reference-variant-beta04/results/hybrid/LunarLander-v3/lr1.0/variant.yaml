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
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 1791.15
  env_steps: 302368
  commit: b70fefb40ceb54132fec81b330104b8abbafa8e4
- seed: 1
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 1796.48
  env_steps: 302560
  commit: b70fefb40ceb54132fec81b330104b8abbafa8e4
- seed: 2
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 2149.67
  env_steps: 302464
  commit: b70fefb40ceb54132fec81b330104b8abbafa8e4
