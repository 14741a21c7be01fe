grid: docs/results/lunarlander-fair/muzero-tuning/grid.yaml
invocations:
- at: '2026-12-22T05:12:45'
  seeds: null
  variants: null
  steps: null
  set: []
- at: '2026-12-22T08:22:55'
  seeds: null
  variants: null
  steps: null
  set: []
runs:
- variant: muzero-preset
  label: MuZero (preset)
  seed: 1000
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-preset/LunarLander-v3/lr0.0/seed1000
- variant: muzero-beta1
  label: MuZero (priority_beta 1)
  seed: 1000
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-beta1/LunarLander-v3/lr0.0/seed1000
- variant: muzero-lrdecay01
  label: MuZero (lr decay 0.1)
  seed: 1000
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-lrdecay01/LunarLander-v3/lr0.0/seed1000
- variant: muzero-preset
  label: MuZero (preset)
  seed: 1001
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-preset/LunarLander-v3/lr0.0/seed1001
- variant: muzero-beta1
  label: MuZero (priority_beta 1)
  seed: 1001
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-beta1/LunarLander-v3/lr0.0/seed1001
- variant: muzero-lrdecay01
  label: MuZero (lr decay 0.1)
  seed: 1001
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-lrdecay01/LunarLander-v3/lr0.0/seed1001
- variant: muzero-preset
  label: MuZero (preset)
  seed: 1002
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-preset/LunarLander-v3/lr0.0/seed1002
- variant: muzero-beta1
  label: MuZero (priority_beta 1)
  seed: 1002
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-beta1/LunarLander-v3/lr0.0/seed1002
- variant: muzero-lrdecay01
  label: MuZero (lr decay 0.1)
  seed: 1002
  run_dir: docs/results/lunarlander-fair/muzero-tuning/runs/muzero-lrdecay01/LunarLander-v3/lr0.0/seed1002
