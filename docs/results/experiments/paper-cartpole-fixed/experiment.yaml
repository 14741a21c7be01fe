grid: paper-cartpole
seeds: null
variants: null
steps: null
set: []
runs:
- variant: muzero
  label: MuZero
  seed: 0
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/default/CartPole-v1/lr0.0/seed0
- variant: half-lg
  label: 1/2 l^g
  seed: 0
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr0.5/seed0
- variant: lg
  label: l^g
  seed: 0
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr1.0/seed0
- variant: half-lc
  label: 1/2 l^c
  seed: 0
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr0.5/seed0
- variant: lc
  label: l^c
  seed: 0
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr1.0/seed0
- variant: half-lg-half-lc
  label: 1/2 l^g + 1/2 l^c
  seed: 0
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr0.5/seed0
- variant: lg-lc
  label: l^g + l^c
  seed: 0
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr1.0/seed0
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 0
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/pretrained/CartPole-v1/lr1.0/seed0
- variant: muzero
  label: MuZero
  seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/default/CartPole-v1/lr0.0/seed1
- variant: half-lg
  label: 1/2 l^g
  seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr0.5/seed1
- variant: lg
  label: l^g
  seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr1.0/seed1
- variant: half-lc
  label: 1/2 l^c
  seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr0.5/seed1
- variant: lc
  label: l^c
  seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr1.0/seed1
- variant: half-lg-half-lc
  label: 1/2 l^g + 1/2 l^c
  seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr0.5/seed1
- variant: lg-lc
  label: l^g + l^c
  seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr1.0/seed1
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 1
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/pretrained/CartPole-v1/lr1.0/seed1
- variant: muzero
  label: MuZero
  seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/default/CartPole-v1/lr0.0/seed2
- variant: half-lg
  label: 1/2 l^g
  seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr0.5/seed2
- variant: lg
  label: l^g
  seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr1.0/seed2
- variant: half-lc
  label: 1/2 l^c
  seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr0.5/seed2
- variant: lc
  label: l^c
  seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr1.0/seed2
- variant: half-lg-half-lc
  label: 1/2 l^g + 1/2 l^c
  seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr0.5/seed2
- variant: lg-lc
  label: l^g + l^c
  seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr1.0/seed2
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 2
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/pretrained/CartPole-v1/lr1.0/seed2
- variant: muzero
  label: MuZero
  seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/default/CartPole-v1/lr0.0/seed3
- variant: half-lg
  label: 1/2 l^g
  seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr0.5/seed3
- variant: lg
  label: l^g
  seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr1.0/seed3
- variant: half-lc
  label: 1/2 l^c
  seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr0.5/seed3
- variant: lc
  label: l^c
  seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr1.0/seed3
- variant: half-lg-half-lc
  label: 1/2 l^g + 1/2 l^c
  seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr0.5/seed3
- variant: lg-lc
  label: l^g + l^c
  seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr1.0/seed3
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 3
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/pretrained/CartPole-v1/lr1.0/seed3
- variant: muzero
  label: MuZero
  seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/default/CartPole-v1/lr0.0/seed4
- variant: half-lg
  label: 1/2 l^g
  seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr0.5/seed4
- variant: lg
  label: l^g
  seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/reconstruction/CartPole-v1/lr1.0/seed4
- variant: half-lc
  label: 1/2 l^c
  seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr0.5/seed4
- variant: lc
  label: l^c
  seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/consistency/CartPole-v1/lr1.0/seed4
- variant: half-lg-half-lc
  label: 1/2 l^g + 1/2 l^c
  seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr0.5/seed4
- variant: lg-lc
  label: l^g + l^c
  seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/hybrid/CartPole-v1/lr1.0/seed4
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 4
  run_dir: docs/results/experiments/paper-cartpole-fixed/runs/pretrained/CartPole-v1/lr1.0/seed4
