grid: docs/results/lunarlander-solved/grid-discount0995/grid.yaml
invocations:
- seeds: 3
  variants: muzero
  steps: null
  set: []
- at: '2026-12-21T12:16:50'
  seeds: 9
  variants: lg-lc
  steps: null
  set: []
runs:
- variant: muzero
  label: MuZero
  seed: 0
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/default/LunarLander-v3/lr0.0/seed0
- variant: muzero
  label: MuZero
  seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/default/LunarLander-v3/lr0.0/seed1
- variant: muzero
  label: MuZero
  seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/default/LunarLander-v3/lr0.0/seed2
- variant: lg-lc
  label: l^g + l^c
  seed: 0
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed0
- variant: lg-lc
  label: l^g + l^c
  seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed1
- variant: lg-lc
  label: l^g + l^c
  seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed2
- variant: lg-lc
  label: l^g + l^c
  seed: 3
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed3
- variant: lg-lc
  label: l^g + l^c
  seed: 4
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed4
- variant: lg-lc
  label: l^g + l^c
  seed: 5
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed5
- variant: lg-lc
  label: l^g + l^c
  seed: 6
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed6
- variant: lg-lc
  label: l^g + l^c
  seed: 7
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed7
- variant: lg-lc
  label: l^g + l^c
  seed: 8
  run_dir: docs/results/lunarlander-solved/grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed8
