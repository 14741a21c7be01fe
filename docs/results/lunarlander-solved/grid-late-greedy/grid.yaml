# Issue 13's grid on the `lunarlander` preset with the changes that learned sooner in session 16
# (the actor held to 20 decisions per training step, `train_steps_per_env_step: 0.05`; the
# learning rate decayed to a tenth over the run, `lr_decay_rate: 0.1`, `lr_decay_steps: 30000`)
# and the actors drawing closer to the greedy search in the second half (visit temperature 0.1
# from step 15,000: their newest games crashed 9-51 % at the end, more than the greedy final
# checkpoints in 10 of 12 runs), evaluated on 8 episodes instead of 4 (the final window's own
# noise: 7 evaluations of 4 episodes had a std of 40-103 within one run). MuZero and l^g + l^c on
# LunarLander-v3 as gymnasium ships it, rewards unscaled, 3 seeds, 30,000 training steps. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-late-greedy/grid.yaml \
#       --jobs 3 --out docs/results/lunarlander-solved/grid-late-greedy
# (--variants lg-lc first, to read l^g + l^c before MuZero runs). Format:
# muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-late-greedy
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  train_steps_per_env_step: 0.05
  lr_decay_rate: 0.1
  lr_decay_steps: 30000
  visit_softmax_temperatures: [[0, 0.35], [15000, 0.1]]
  eval_episodes: 8
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
