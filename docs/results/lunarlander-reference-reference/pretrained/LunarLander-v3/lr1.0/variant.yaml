name: lg-lc-pre
label: l^g + l^c pre
group: pretrained
weight: '1.0'
env: LunarLander-v3
seeds:
- 0
- 1
- 2
- 3
- 4
protocol: reference
seeds_planned:
- 0
- 1
- 2
- 3
- 4
training_steps: 30000
pretrain_steps: 5000
overrides:
  reconstruction_weight: 1.0
  consistency_weight: 1.0
  pretrain_steps: 5000
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/pretrained/LunarLander-v3/lr1.0/seed0
  wall_s: 743.73
  env_steps: 70453
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/pretrained/LunarLander-v3/lr1.0/seed1
  wall_s: 967.49
  env_steps: 70655
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/pretrained/LunarLander-v3/lr1.0/seed2
  wall_s: 971.4
  env_steps: 70288
- seed: 3
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/pretrained/LunarLander-v3/lr1.0/seed3
  wall_s: 980.68
  env_steps: 70216
- seed: 4
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/pretrained/LunarLander-v3/lr1.0/seed4
  wall_s: 638.4
  env_steps: 70433
