grid: paper-cartpole-sample-limited
seeds: null
variants: muzero,lg-lc
steps: null
set: []
runs:
- variant: muzero
  label: MuZero
  seed: 0
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/default/CartPole-v1/lr0.0/seed0
- variant: lg-lc
  label: l^g + l^c
  seed: 0
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/hybrid/CartPole-v1/lr1.0/seed0
- variant: muzero
  label: MuZero
  seed: 1
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/default/CartPole-v1/lr0.0/seed1
- variant: lg-lc
  label: l^g + l^c
  seed: 1
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/hybrid/CartPole-v1/lr1.0/seed1
- variant: muzero
  label: MuZero
  seed: 2
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/default/CartPole-v1/lr0.0/seed2
- variant: lg-lc
  label: l^g + l^c
  seed: 2
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/hybrid/CartPole-v1/lr1.0/seed2
- variant: muzero
  label: MuZero
  seed: 3
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/default/CartPole-v1/lr0.0/seed3
- variant: lg-lc
  label: l^g + l^c
  seed: 3
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/hybrid/CartPole-v1/lr1.0/seed3
- variant: muzero
  label: MuZero
  seed: 4
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/default/CartPole-v1/lr0.0/seed4
- variant: lg-lc
  label: l^g + l^c
  seed: 4
  run_dir: docs/results/experiments/paper-cartpole-sample-limited-fixed/runs/hybrid/CartPole-v1/lr1.0/seed4
