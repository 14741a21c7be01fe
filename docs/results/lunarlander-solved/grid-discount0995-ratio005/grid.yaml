# Issue 13's grid on the `lunarlander` preset with the two changes that came closest to the goal
# together: discount 0.995 a decision (grid-discount0995/: 202.2 +- 23.1 over 6 seeds, 4 of 6 at
# 200) and the actor held to 20 decisions per training step instead of 10
# (train_steps_per_env_step=0.05: twice the fresh games for the same training steps; its first
# grid read 215.3 +- 56.6, its second 163.8 +- 41.8). At 0.995 flying back to the pad is worth
# the delay; more fresh games show the learner more of the touchdowns the current policy makes.
# Evaluated on 8 episodes instead of 4. l^g + l^c first (--variants lg-lc), MuZero beside it
# once it is read; LunarLander-v3 as gymnasium ships it, rewards unscaled, 30,000 training steps.
# Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-discount0995-ratio005/grid.yaml \
#       --jobs 3 --variants lg-lc --out docs/results/lunarlander-solved/grid-discount0995-ratio005
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-discount0995-ratio005
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  discount: 0.995
  train_steps_per_env_step: 0.05
  eval_episodes: 8
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
