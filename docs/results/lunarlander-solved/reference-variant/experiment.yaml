grid: docs/results/lunarlander-solved/reference-variant/reference-variant-grid.yaml
seeds: null
variants: null
steps: null
set: []
runs:
- variant: lg-lc
  label: l^g + l^c
  seed: 0
  run_dir: docs/results/lunarlander-solved/reference-variant/runs/hybrid/LunarLander-v3/lr1.0/seed0
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 0
  run_dir: docs/results/lunarlander-solved/reference-variant/runs/pretrained/LunarLander-v3/lr1.0/seed0
- variant: lg-lc
  label: l^g + l^c
  seed: 1
  run_dir: docs/results/lunarlander-solved/reference-variant/runs/hybrid/LunarLander-v3/lr1.0/seed1
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 1
  run_dir: docs/results/lunarlander-solved/reference-variant/runs/pretrained/LunarLander-v3/lr1.0/seed1
- variant: lg-lc
  label: l^g + l^c
  seed: 2
  run_dir: docs/results/lunarlander-solved/reference-variant/runs/hybrid/LunarLander-v3/lr1.0/seed2
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 2
  run_dir: docs/results/lunarlander-solved/reference-variant/runs/pretrained/LunarLander-v3/lr1.0/seed2
