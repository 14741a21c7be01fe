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
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 3502.48
  env_steps: 302528
  commit: a8783b0183c52407eea355367d9e917958fd26b8+uncommitted
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 2545.76
  env_steps: 303360
  commit: 93fe55973f7f8b777d05de8a07b0dab2ff63b9c3
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 2196.97
  env_steps: 302688
  commit: 0922aed2b595f245190180f65a9df4a491eee537
