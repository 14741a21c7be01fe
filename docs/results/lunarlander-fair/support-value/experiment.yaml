grid: docs/results/lunarlander-fair/support-value/grid.yaml
invocations:
- at: '2026-12-25T02:54:01'
  seeds: null
  variants: null
  steps: null
  set: []
runs:
- variant: muzero
  label: MuZero
  seed: 2007
  run_dir: docs/results/lunarlander-fair/support-value/runs/default/LunarLander-v3/lr0.0/seed2007
- variant: lg-lc
  label: l^g + l^c
  seed: 2007
  run_dir: docs/results/lunarlander-fair/support-value/runs/hybrid/LunarLander-v3/lr1.0/seed2007
- variant: muzero
  label: MuZero
  seed: 2008
  run_dir: docs/results/lunarlander-fair/support-value/runs/default/LunarLander-v3/lr0.0/seed2008
- variant: lg-lc
  label: l^g + l^c
  seed: 2008
  run_dir: docs/results/lunarlander-fair/support-value/runs/hybrid/LunarLander-v3/lr1.0/seed2008
- variant: muzero
  label: MuZero
  seed: 2009
  run_dir: docs/results/lunarlander-fair/support-value/runs/default/LunarLander-v3/lr0.0/seed2009
- variant: lg-lc
  label: l^g + l^c
  seed: 2009
  run_dir: docs/results/lunarlander-fair/support-value/runs/hybrid/LunarLander-v3/lr1.0/seed2009
