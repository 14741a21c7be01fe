# MuZero's tuning round of the fair comparison (preregistration.md there): 3 settings x the
# tuning seeds 1000-1002, 30,000 training steps each, on the `lunarlander` preset with both
# self-supervised weights 0. Made with
#   nice -n 19 .venv/bin/muzero experiment docs/results/lunarlander-fair/muzero-tuning/grid.yaml \
#       --jobs 3 --out docs/results/lunarlander-fair/muzero-tuning
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-fair-muzero-tuning
base: lunarlander
seeds: [1000, 1001, 1002]
set:
  training_steps: 30000
variants:
  - {name: muzero-preset, label: MuZero (preset), group: muzero-preset, weight: 0.0}
  - name: muzero-beta1
    label: MuZero (priority_beta 1)
    group: muzero-beta1
    weight: 0.0
    set: {priority_beta: 1.0}
  - name: muzero-lrdecay01
    label: MuZero (lr decay 0.1)
    group: muzero-lrdecay01
    weight: 0.0
    set: {lr_decay_rate: 0.1, lr_decay_steps: 30000}
