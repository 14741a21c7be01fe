grid: paper-lunarlander
seeds: null
variants: null
steps: null
set: []
runs:
- variant: muzero
  label: MuZero
  seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/default/LunarLander-v3/lr0.0/seed0
- variant: lg
  label: l^g
  seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/reconstruction/LunarLander-v3/lr1.0/seed0
- variant: lc
  label: l^c
  seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/consistency/LunarLander-v3/lr1.0/seed0
- variant: lg-lc
  label: l^g + l^c
  seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/hybrid/LunarLander-v3/lr1.0/seed0
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 0
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/pretrained/LunarLander-v3/lr1.0/seed0
- variant: muzero
  label: MuZero
  seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/default/LunarLander-v3/lr0.0/seed1
- variant: lg
  label: l^g
  seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/reconstruction/LunarLander-v3/lr1.0/seed1
- variant: lc
  label: l^c
  seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/consistency/LunarLander-v3/lr1.0/seed1
- variant: lg-lc
  label: l^g + l^c
  seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/hybrid/LunarLander-v3/lr1.0/seed1
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 1
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/pretrained/LunarLander-v3/lr1.0/seed1
- variant: muzero
  label: MuZero
  seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/default/LunarLander-v3/lr0.0/seed2
- variant: lg
  label: l^g
  seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/reconstruction/LunarLander-v3/lr1.0/seed2
- variant: lc
  label: l^c
  seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/consistency/LunarLander-v3/lr1.0/seed2
- variant: lg-lc
  label: l^g + l^c
  seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/hybrid/LunarLander-v3/lr1.0/seed2
- variant: lg-lc-pre
  label: l^g + l^c pre
  seed: 2
  run_dir: docs/results/experiments/paper-lunarlander-fixed/runs/pretrained/LunarLander-v3/lr1.0/seed2
