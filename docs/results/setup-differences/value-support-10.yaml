# A setup difference measured (docs/results/README.md, "Setup differences"): the reference code's
# value support, 10 bins a side (h^-1(10) ~ 117: CartPole's discounted returns reach ~333 at
# discount 0.997, so its value targets are capped), against this repository's 20 (h^-1(20) ~ 422).
# MuZero at the reference's budget, 10 seeds, otherwise exactly `paper-cartpole-reference-budget`,
# whose MuZero runs (value support 20) are the comparison:
#   .venv/bin/muzero experiment docs/results/setup-differences/value-support-10.yaml \
#       --out docs/results/setup-differences/value-support-10
#   .venv/bin/python muzero_research/scripts/compare_grids.py --pair \
#       docs/results/experiments/paper-cartpole-reference-budget docs/results/setup-differences/value-support-10
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: value-support-10
base: cartpole
seeds: 10
set:
  training_steps: 10000
  train_steps_per_env_step: 1.5
  num_envs: 1
  reference_eval_interval: 100
  value_support_size: 10
  max_abs_return: 117  # what 10 bins hold: the config refuses a support smaller than this; targets above are clipped
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
