# Issue 33 item 6: the fair finals (../final/grid.yaml) rerun with one change, support_space
# "value" (muzero_core/support.py): the reward and value heads trained on two-hot targets
# between their bins' values and read as the mean of their distribution, instead of MuZero's
# h^-1 of the mean bin, which reads a 20 % crash risk of -100 as -7 (../endings.md). The seeds
# are the finals' whose final checkpoints were measured there (2007-2009), so every run has its
# "before" on the same seed: --deterministic makes the finals' runs repeat exactly, and the
# support is the only difference. Made with, from a worktree of one fixed commit:
#   nice -n 19 .venv/bin/muzero experiment docs/results/lunarlander-fair/support-value/grid.yaml \
#       --jobs 3 --out docs/results/lunarlander-fair/support-value
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-fair-support-value
base: lunarlander
seeds: [2007, 2008, 2009]
set:
  training_steps: 30000
  deterministic: true
  support_space: value
variants:
  - name: muzero
    label: MuZero
    group: default
    weight: 0.0
    set: {reconstruction_weight: 0.0, consistency_weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
