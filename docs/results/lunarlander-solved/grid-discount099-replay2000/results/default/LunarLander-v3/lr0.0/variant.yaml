name: muzero
label: MuZero
group: default
weight: '0.0'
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
overrides: {}
runs:
- seed: 0
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/default/LunarLander-v3/lr0.0/seed0
  wall_s: 3010.19
  env_steps: 303168
  commit: a8783b0183c52407eea355367d9e917958fd26b8+uncommitted
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/default/LunarLander-v3/lr0.0/seed1
  wall_s: 2953.56
  env_steps: 302784
  commit: a8783b0183c52407eea355367d9e917958fd26b8+uncommitted
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/default/LunarLander-v3/lr0.0/seed2
  wall_s: 2260.28
  env_steps: 304224
  commit: 93fe55973f7f8b777d05de8a07b0dab2ff63b9c3
