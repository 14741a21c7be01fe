name: lc
label: l^c
group: consistency
weight: '1.0'
env: LunarLander-v3
seeds:
- 0
protocol: reference
seeds_planned:
- 0
- 1
- 2
- 3
- 4
training_steps: 30000
pretrain_steps: 0
overrides:
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/consistency/LunarLander-v3/lr1.0/seed0
  wall_s: 771.5
  env_steps: 60267
