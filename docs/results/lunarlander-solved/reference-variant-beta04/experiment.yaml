grid: docs/results/lunarlander-solved/reference-variant-beta04/grid.yaml
invocations:
- at: '2026-12-21T17:53:52'
  seeds: null
  variants: null
  steps: null
  set: []
runs:
- variant: lg-lc
  label: l^g + l^c
  seed: 0
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed0
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 0
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/pretrained/LunarLander-v3/lr1.0/seed0
- variant: lg-lc
  label: l^g + l^c
  seed: 1
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed1
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 1
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/pretrained/LunarLander-v3/lr1.0/seed1
- variant: lg-lc
  label: l^g + l^c
  seed: 2
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed2
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 2
  run_dir: docs/results/lunarlander-solved/reference-variant-beta04/runs/pretrained/LunarLander-v3/lr1.0/seed2
