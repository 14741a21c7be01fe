# The paper's question where the paper asked it, on gymnasium's LunarLander-v3 (issue 33 item 5):
# MuZero against l^g + l^c at the reference code's data budget, beside the committed runs of the
# same budget on the reference code's own LunarLander (../experiments/paper-lunarlander-reference,
# env_variant reference-deterministic, seeds 0-4). Everything as that grid but the environment:
# the paper's Table I settings (preset paper-lunarlander: batch 64), 30,000 training steps, one
# game at a time, 0.5 training steps per env step (~60,000 decisions = frames, no action repeat),
# the reference's test protocol every 100 steps beside the greedy evaluations. The same settings
# for both variants (nobody tuned either here); seeds 0-4 as the reference-variant grid, so
# the two environments pair seed by seed. --deterministic: a run repeats exactly.
# Made with, from a worktree of one fixed commit:
#   nice -n 19 .venv/bin/muzero experiment docs/results/lunarlander-reference-budget-v3/grid.yaml \
#       --jobs 2 --out docs/results/lunarlander-reference-budget-v3
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-reference-budget-v3
base: paper-lunarlander
seeds: [0, 1, 2, 3, 4]
set:
  training_steps: 30000
  train_steps_per_env_step: 0.5
  num_envs: 1
  reference_eval_interval: 100
  deterministic: true
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
