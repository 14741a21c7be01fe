# Issue 13's grid on the `lunarlander` preset as it is (discount 0.99, the last 2,000 games) with
# the importance weights of prioritised replay at beta 0.4 instead of 1. Why: positions are drawn
# in proportion to |v^0 - z|^0.5, and with beta 1 the weights (N P(i))^-1 undo that in
# expectation: the gradient is the uniform one, only noisier. The positions with the largest
# value errors are the touchdowns and crashes, where a greedy checkpoint gains or loses the goal
# (diagnosis.md: a touchdown off the pad crashes 31 % of the time, over it 5 %); at beta 0.4 the
# learner weighs them more. 8 episodes an evaluation. These are now the `lunarlander` preset's
# own settings. LunarLander-v3 as gymnasium ships it, rewards unscaled, 30,000 training steps.
# Made with (l^g + l^c first, then MuZero, then three more seeds of l^g + l^c, then of MuZero;
# finished runs are skipped)
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-beta04/grid.yaml \
#       --jobs 3 --variants lg-lc --out docs/results/lunarlander-solved/grid-beta04
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-beta04/grid.yaml \
#       --jobs 3 --variants muzero --out docs/results/lunarlander-solved/grid-beta04
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-beta04/grid.yaml \
#       --jobs 3 --variants lg-lc --seeds 6 --out docs/results/lunarlander-solved/grid-beta04
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-beta04/grid.yaml \
#       --jobs 3 --variants muzero --seeds 6 --out docs/results/lunarlander-solved/grid-beta04
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-beta04
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  priority_beta: 0.4
  eval_episodes: 8
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
