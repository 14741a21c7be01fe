# The next grid for issue 13 (not run yet): MuZero and l^g + l^c on LunarLander-v3, 3 seeds, 30,000
# training steps: the form of the grid for a candidate (diagnosis.md). Its `set:` holds the wider
# network screened there, which did NOT hold up (final 10 % 168.0, -37.8, 33.1 on seeds 0-2
# against the preset's 143.4, -11.7, 152.6): replace it with the next candidate's keys before
# running. Everything else is the `lunarlander` preset.
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/lunarlander-wide.yaml --jobs 1 \
#       --out docs/results/lunarlander-solved
# Format: muzero_cli/experiments/paper-cartpole.yaml.
name: lunarlander-wide
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  # deviation from the paper's [64] hidden units and 10-unit state: the 64-unit, 10-state model's
  # reward error (1.19 at k = 1) is as large as the mean |reward| it predicts (1.54), and the
  # greedy policy mostly hovered to the time limit; with 128 and 16 it landed 16 of 20 at the end
  # on seed 0, but 8 of 20 on seed 1 and 0 of 20 on seed 2 (all hovering)
  hidden: [128]
  state_dim: 16
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
