name: lg-lc
label: l^g + l^c
group: hybrid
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
  reconstruction_weight: 1.0
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/lunarlander-reference-budget-v3/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 1628.78
  env_steps: 60168
  commit: 2401c2373145710ec43a4e42c5df61cf8b06b1d4
- seed: 1
  run_dir: docs/results/lunarlander-reference-budget-v3/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 2227.49
  env_steps: 60300
  commit: 2401c2373145710ec43a4e42c5df61cf8b06b1d4
- seed: 2
  run_dir: docs/results/lunarlander-reference-budget-v3/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 2075.91
  env_steps: 60326
  commit: 2401c2373145710ec43a4e42c5df61cf8b06b1d4
- seed: 3
  run_dir: docs/results/lunarlander-reference-budget-v3/runs/hybrid/LunarLander-v3/lr1.0/seed3
  wall_s: 719.4
  env_steps: 60008
  commit: 2401c2373145710ec43a4e42c5df61cf8b06b1d4
- seed: 4
  run_dir: docs/results/lunarlander-reference-budget-v3/runs/hybrid/LunarLander-v3/lr1.0/seed4
  wall_s: 626.06
  env_steps: 60389
  commit: 2401c2373145710ec43a4e42c5df61cf8b06b1d4
