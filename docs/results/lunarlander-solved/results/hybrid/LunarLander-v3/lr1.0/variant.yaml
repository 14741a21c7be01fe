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
  run_dir: docs/results/lunarlander-solved/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 1448.04
  env_steps: 304000
  commit: ba15c98eb0ae14d6168f49d0b44769132db9a10b
- seed: 1
  run_dir: docs/results/lunarlander-solved/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 937.39
  env_steps: 303648
  commit: 6722424529d6997e3afe53ce9fd02b75879f1103
- seed: 2
  run_dir: docs/results/lunarlander-solved/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 965.26
  env_steps: 304288
  commit: 6722424529d6997e3afe53ce9fd02b75879f1103
