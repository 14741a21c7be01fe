grid: docs/results/lunarlander-solved/grid-discount099-replay2000/grid.yaml
seeds: null
variants: null
steps: null
set: []
runs:
- variant: muzero
  label: MuZero
  seed: 0
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/default/LunarLander-v3/lr0.0/seed0
- variant: lg-lc
  label: l^g + l^c
  seed: 0
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed0
- variant: muzero
  label: MuZero
  seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/default/LunarLander-v3/lr0.0/seed1
- variant: lg-lc
  label: l^g + l^c
  seed: 1
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed1
- variant: muzero
  label: MuZero
  seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/default/LunarLander-v3/lr0.0/seed2
- variant: lg-lc
  label: l^g + l^c
  seed: 2
  run_dir: docs/results/lunarlander-solved/grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed2
