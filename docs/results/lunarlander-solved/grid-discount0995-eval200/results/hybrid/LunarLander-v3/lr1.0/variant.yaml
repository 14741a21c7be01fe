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
  run_dir: docs/results/lunarlander-solved/grid-discount0995-eval200/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 2202.49
  env_steps: 303392
  commit: 7f066331486074ee53529e51893c542fc0bc3e34
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount0995-eval200/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 2209.23
  env_steps: 304160
  commit: 7f066331486074ee53529e51893c542fc0bc3e34
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount0995-eval200/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 2215.95
  env_steps: 303520
  commit: 7f066331486074ee53529e51893c542fc0bc3e34
