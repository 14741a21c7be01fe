grid: docs/results/lunarlander-fair/final/grid.yaml
invocations:
- at: '2026-12-22T11:58:39'
  seeds: null
  variants: null
  steps: null
  set: []
runs:
- variant: muzero
  label: MuZero
  seed: 2000
  run_dir: docs/results/lunarlander-fair/final/runs/default/LunarLander-v3/lr0.0/seed2000
- variant: lg-lc
  label: l^g + l^c
  seed: 2000
  run_dir: docs/results/lunarlander-fair/final/runs/hybrid/LunarLander-v3/lr1.0/seed2000
- variant: muzero
  label: MuZero
  seed: 2001
  run_dir: docs/results/lunarlander-fair/final/runs/default/LunarLander-v3/lr0.0/seed2001
- variant: lg-lc
  label: l^g + l^c
  seed: 2001
  run_dir: docs/results/lunarlander-fair/final/runs/hybrid/LunarLander-v3/lr1.0/seed2001
- variant: muzero
  label: MuZero
  seed: 2002
  run_dir: docs/results/lunarlander-fair/final/runs/default/LunarLander-v3/lr0.0/seed2002
- variant: lg-lc
  label: l^g + l^c
  seed: 2002
  run_dir: docs/results/lunarlander-fair/final/runs/hybrid/LunarLander-v3/lr1.0/seed2002
- variant: muzero
  label: MuZero
  seed: 2003
  run_dir: docs/results/lunarlander-fair/final/runs/default/LunarLander-v3/lr0.0/seed2003
- variant: lg-lc
  label: l^g + l^c
  seed: 2003
  run_dir: docs/results/lunarlander-fair/final/runs/hybrid/LunarLander-v3/lr1.0/seed2003
- variant: muzero
  label: MuZero
  seed: 2004
  run_dir: docs/results/lunarlander-fair/final/runs/default/LunarLander-v3/lr0.0/seed2004
- variant: lg-lc
  label: l^g + l^c
  seed: 2004
  run_dir: docs/results/lunarlander-fair/final/runs/hybrid/LunarLander-v3/lr1.0/seed2004
- variant: muzero
  label: MuZero
  seed: 2005
  run_dir: docs/results/lunarlander-fair/final/runs/default/LunarLander-v3/lr0.0/seed2005
- variant: lg-lc
  label: l^g + l^c
  seed: 2005
  run_dir: docs/results/lunarlander-fair/final/runs/hybrid/LunarLander-v3/lr1.0/seed2005
- variant: muzero
  label: MuZero
  seed: 2006
  run_dir: docs/results/lunarlander-fair/final/runs/default/LunarLander-v3/lr0.0/seed2006
- variant: lg-lc
  label: l^g + l^c
  seed: 2006
  run_dir: docs/results/lunarlander-fair/final/runs/hybrid/LunarLander-v3/lr1.0/seed2006
- variant: muzero
  label: MuZero
  seed: 2007
  run_dir: docs/results/lunarlander-fair/final/runs/default/LunarLander-v3/lr0.0/seed2007
- variant: lg-lc
  label: l^g + l^c
  seed: 2007
  run_dir: docs/results/lunarlander-fair/final/runs/hybrid/LunarLander-v3/lr1.0/seed2007
- variant: muzero
  label: MuZero
  seed: 2008
  run_dir: docs/results/lunarlander-fair/final/runs/default/LunarLander-v3/lr0.0/seed2008
- variant: lg-lc
  label: l^g + l^c
  seed: 2008
  run_dir: docs/results/lunarlander-fair/final/runs/hybrid/LunarLander-v3/lr1.0/seed2008
- variant: muzero
  label: MuZero
  seed: 2009
  run_dir: docs/results/lunarlander-fair/final/runs/default/LunarLander-v3/lr0.0/seed2009
- variant: lg-lc
  label: l^g + l^c
  seed: 2009
  run_dir: docs/results/lunarlander-fair/final/runs/hybrid/LunarLander-v3/lr1.0/seed2009
