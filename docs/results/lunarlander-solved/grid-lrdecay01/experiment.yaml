grid: docs/results/lunarlander-solved/grid-lrdecay01/grid.yaml
invocations:
- at: '2026-12-21T14:39:29'
  seeds: null
  variants: lg-lc
  steps: null
  set: []
runs:
- variant: lg-lc
  label: l^g + l^c
  seed: 0
  run_dir: docs/results/lunarlander-solved/grid-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed0
- variant: lg-lc
  label: l^g + l^c
  seed: 1
  run_dir: docs/results/lunarlander-solved/grid-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed1
- variant: lg-lc
  label: l^g + l^c
  seed: 2
  run_dir: docs/results/lunarlander-solved/grid-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed2
