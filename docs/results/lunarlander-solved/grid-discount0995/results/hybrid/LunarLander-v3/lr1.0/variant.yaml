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
- 5
- 6
- 7
- 8
protocol: greedy
seeds_planned:
- 0
- 1
- 2
- 3
- 4
- 5
- 6
- 7
- 8
training_steps: 30000
pretrain_steps: 0
overrides:
  reconstruction_weight: 1.0
  consistency_weight: 1.0
runs:
- seed: 0
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed0
  wall_s: 1705.82
  env_steps: 303232
  commit: 171337b13acf09f1287fcf32bb256537e1ddd078
- seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed1
  wall_s: 1703.63
  env_steps: 302400
  commit: 171337b13acf09f1287fcf32bb256537e1ddd078
- seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed2
  wall_s: 1709.09
  env_steps: 303232
  commit: 171337b13acf09f1287fcf32bb256537e1ddd078
- seed: 3
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed3
  wall_s: 1933.56
  env_steps: 302976
  commit: 171337b13acf09f1287fcf32bb256537e1ddd078
- seed: 4
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed4
  wall_s: 1940.67
  env_steps: 303456
  commit: 171337b13acf09f1287fcf32bb256537e1ddd078
- seed: 5
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed5
  wall_s: 1924.45
  env_steps: 304320
  commit: 171337b13acf09f1287fcf32bb256537e1ddd078
- seed: 6
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed6
  wall_s: 3370.22
  env_steps: 303360
  commit: 1ff7510c7367682ad8a3f445ba6056ea3f9eca2c
- seed: 7
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed7
  wall_s: 3363.41
  env_steps: 303712
  commit: 1ff7510c7367682ad8a3f445ba6056ea3f9eca2c
- seed: 8
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed8
  wall_s: 3364.88
  env_steps: 304000
  commit: 1ff7510c7367682ad8a3f445ba6056ea3f9eca2c
