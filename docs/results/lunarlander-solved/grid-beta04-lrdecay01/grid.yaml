# Issue 13's grid on the `lunarlander` preset as it is (discount 0.99, the last 2,000 games) with
# the two changes of session 20 together: the importance weights of prioritised replay at beta
# 0.4 instead of 1 (grid-beta04/: the learner weighs the positions with large value errors, the
# touchdowns and crashes, more) and the learning rate decayed to a tenth over the run
# (grid-lrdecay01/: neighbouring checkpoints of the final window closer together). Each alone
# ended above the preset's grid on two of three seeds. 8 episodes an evaluation. l^g + l^c first
# (--variants lg-lc); LunarLander-v3 as gymnasium ships it, rewards unscaled, 30,000 training
# steps. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-beta04-lrdecay01/grid.yaml \
#       --jobs 3 --variants lg-lc --out docs/results/lunarlander-solved/grid-beta04-lrdecay01
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-beta04-lrdecay01
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  priority_beta: 0.4
  lr_decay_rate: 0.1
  lr_decay_steps: 30000
  eval_episodes: 8
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
