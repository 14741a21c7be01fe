# The final comparison of the fair LunarLander protocol (../preregistration.md): both variants on
# the fresh seeds 2000-2009, 30,000 training steps, the same code commit, --deterministic (one
# thread, a fixed order: a run repeats exactly), 3 runs side by side. MuZero's setting is the
# winner of its tuning round (../muzero-tuning/: muzero-preset, final 10 % 212.5 over seeds
# 1000-1002, against 197.0 for priority_beta 1 and 169.2 for lr decay 0.1), i.e. the preset
# with both self-supervised weights 0; l^g + l^c is the preset with both weights 1, untuned here.
# Made with, from a worktree of one fixed commit (runs resume through --resume):
#   nice -n 19 .venv/bin/muzero experiment docs/results/lunarlander-fair/final/grid.yaml \
#       --jobs 3 --out docs/results/lunarlander-fair/final
# then, per run, the field's "solved" check on its final checkpoint:
#   .venv/bin/python -m muzero_research.scripts.lunarlander_outcomes RUN --episodes 100 --seed 900000
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-fair-final
base: lunarlander
seeds: [2000, 2001, 2002, 2003, 2004, 2005, 2006, 2007, 2008, 2009]
set:
  training_steps: 30000
  deterministic: true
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
