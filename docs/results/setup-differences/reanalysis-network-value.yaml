# A setup difference measured (docs/results/README.md, "Setup differences"): what reanalysis
# recomputes. The reference code's reanalyse worker refreshed only the value targets, from the
# network's value of each stored observation (no search), and kept the self-play policies; here a
# refresh is a fresh search (MuZero Reanalyze: policy and value). `reanalyze_targets:
# network-value` is the reference's refresh; the number of positions refreshed is the same
# (reanalyze_fraction 0.25 of the positions searched), so only what a refresh computes differs.
# MuZero at the reference's budget, 10 seeds, otherwise exactly `paper-cartpole-reference-budget`,
# whose MuZero runs (a search per refresh) are the comparison:
#   .venv/bin/muzero experiment docs/results/setup-differences/reanalysis-network-value.yaml \
#       --out docs/results/setup-differences/reanalysis-network-value
#   .venv/bin/python muzero_research/scripts/compare_grids.py --pair \
#       docs/results/experiments/paper-cartpole-reference-budget docs/results/setup-differences/reanalysis-network-value
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: reanalysis-network-value
base: cartpole
seeds: 10
set:
  training_steps: 10000
  train_steps_per_env_step: 1.5
  num_envs: 1
  reference_eval_interval: 100
  reanalyze_targets: network-value
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
