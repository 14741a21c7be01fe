grid: docs/results/lunarlander-solved/grid-discount0995-batch512/grid.yaml
seeds: null
variants: lg-lc
steps: null
set: []
runs:
- variant: lg-lc
  label: l^g + l^c
  seed: 0
  run_dir: docs/results/lunarlander-solved/grid-discount0995-batch512/runs/hybrid/LunarLander-v3/lr1.0/seed0
- variant: lg-lc
  label: l^g + l^c
  seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount0995-batch512/runs/hybrid/LunarLander-v3/lr1.0/seed1
- variant: lg-lc
  label: l^g + l^c
  seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount0995-batch512/runs/hybrid/LunarLander-v3/lr1.0/seed2
