grid: docs/results/lunarlander-solved/grid-discount0995/grid.yaml
seeds: 3
variants: muzero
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
