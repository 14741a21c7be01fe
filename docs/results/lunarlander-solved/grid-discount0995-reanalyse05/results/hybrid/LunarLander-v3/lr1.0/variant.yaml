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
  run_dir: docs/results/lunarlander-solved/grid-discount0995-reanalyse05/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 3830.78
  env_steps: 303264
  commit: ffe1c1296fb2c3383187e980a6546eacaaa6edd1
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount0995-reanalyse05/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 3836.71
  env_steps: 303008
  commit: ffe1c1296fb2c3383187e980a6546eacaaa6edd1
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount0995-reanalyse05/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 3862.58
  env_steps: 303488
  commit: ffe1c1296fb2c3383187e980a6546eacaaa6edd1
