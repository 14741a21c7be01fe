name: lc
label: l^c
group: consistency
weight: '1.0'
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
overrides:
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/consistency/LunarLander-v3/lr1.0/seed0
  wall_s: 771.5
  env_steps: 60267
- seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/consistency/LunarLander-v3/lr1.0/seed1
  wall_s: 597.77
  env_steps: 60235
- seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/consistency/LunarLander-v3/lr1.0/seed2
  wall_s: 650.1
  env_steps: 60289
- seed: 3
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/consistency/LunarLander-v3/lr1.0/seed3
  wall_s: 968.94
  env_steps: 60230
- seed: 4
  run_dir: docs/results/experiments/paper-lunarlander-reference/runs/consistency/LunarLander-v3/lr1.0/seed4
  wall_s: 500.16
  env_steps: 60769
