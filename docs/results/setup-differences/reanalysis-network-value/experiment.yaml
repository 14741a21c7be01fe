grid: docs/results/setup-differences/reanalysis-network-value.yaml
seeds: null
variants: null
steps: null
set: []
runs:
- variant: muzero
  label: MuZero
  seed: 0
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed0
- variant: muzero
  label: MuZero
  seed: 1
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed1
- variant: muzero
  label: MuZero
  seed: 2
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed2
- variant: muzero
  label: MuZero
  seed: 3
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed3
- variant: muzero
  label: MuZero
  seed: 4
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed4
- variant: muzero
  label: MuZero
  seed: 5
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed5
- variant: muzero
  label: MuZero
  seed: 6
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed6
- variant: muzero
  label: MuZero
  seed: 7
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed7
- variant: muzero
  label: MuZero
  seed: 8
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed8
- variant: muzero
  label: MuZero
  seed: 9
  run_dir: docs/results/setup-differences/reanalysis-network-value/runs/default/CartPole-v1/lr0.0/seed9
