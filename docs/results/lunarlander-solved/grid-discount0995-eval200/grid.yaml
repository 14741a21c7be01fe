# Issue 13's grid on the `lunarlander` preset with discount 0.995 a decision (grid-discount0995/:
# 202.2 +- 23.1 over 6 seeds, 4 of 6 at 200) and the greedy evaluations searching with 200
# simulations a move instead of 50 (new option eval_simulations; the actors and reanalysis keep
# 50, so training is the same as grid-discount0995/'s). Why: on the final two checkpoints of
# grid-discount0995-ratio005/ (40 greedy episodes each, muzero_research/scripts/lunarlander_outcomes.py
# --simulations) 200 simulations read 197.5 on average against 179.8 with 50, most where a
# checkpoint hovered to the time limit or crashed (+50 to +60 on its weakest seed). Evaluated on 8
# episodes instead of 4. l^g + l^c first (--variants lg-lc); LunarLander-v3 as gymnasium ships it,
# rewards unscaled, 30,000 training steps. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-discount0995-eval200/grid.yaml \
#       --jobs 3 --variants lg-lc --out docs/results/lunarlander-solved/grid-discount0995-eval200
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-discount0995-eval200
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  discount: 0.995
  eval_simulations: 200
  eval_episodes: 8
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
