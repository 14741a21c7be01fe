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
  run_dir: docs/results/lunarlander-solved/grid-wide/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 2238.25
  env_steps: 303456
  commit: 8b2940f310bc296d41fe02d43b35d0dbcd27b064
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-wide/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 2221.62
  env_steps: 303648
  commit: 8b2940f310bc296d41fe02d43b35d0dbcd27b064
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-wide/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 2248.64
  env_steps: 303936
  commit: 8b2940f310bc296d41fe02d43b35d0dbcd27b064
