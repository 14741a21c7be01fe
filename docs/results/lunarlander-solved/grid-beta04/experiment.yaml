grid: docs/results/lunarlander-solved/grid-beta04/grid.yaml
invocations:
- at: '2026-12-21T14:39:29'
  seeds: null
  variants: lg-lc
  steps: null
  set: []
- at: '2026-12-21T16:10:12'
  seeds: null
  variants: muzero
  steps: null
  set: []
- at: '2026-12-21T16:32:35'
  seeds: 6
  variants: lg-lc
  steps: null
  set: []
- at: '2026-12-21T22:04:03'
  seeds: 6
  variants: muzero
  steps: null
  set: []
runs:
- variant: lg-lc
  label: l^g + l^c
  seed: 0
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed0
- variant: lg-lc
  label: l^g + l^c
  seed: 1
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed1
- variant: lg-lc
  label: l^g + l^c
  seed: 2
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed2
- variant: muzero
  label: MuZero
  seed: 0
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed0
- variant: muzero
  label: MuZero
  seed: 1
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed1
- variant: muzero
  label: MuZero
  seed: 2
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed2
- variant: lg-lc
  label: l^g + l^c
  seed: 3
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed3
- variant: lg-lc
  label: l^g + l^c
  seed: 4
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed4
- variant: lg-lc
  label: l^g + l^c
  seed: 5
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed5
- variant: muzero
  label: MuZero
  seed: 3
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed3
- variant: muzero
  label: MuZero
  seed: 4
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed4
- variant: muzero
  label: MuZero
  seed: 5
  run_dir: docs/results/lunarlander-solved/grid-beta04/runs/default/LunarLander-v3/lr0.0/seed5
