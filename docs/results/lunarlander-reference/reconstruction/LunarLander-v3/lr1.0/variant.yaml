name: lg
label: l^g
group: reconstruction
weight: '1.0'
env: LunarLander-v3
seeds:
- 0
protocol: greedy
seeds_planned:
- 0
- 1
- 2
- 3
- 4
training_steps: 30000
pretrain_steps: 0
overrides:
  reconstruction_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/reconstruction/LunarLander-v3/lr1.0/seed0
  wall_s: 697.52
  env_steps: 60471
