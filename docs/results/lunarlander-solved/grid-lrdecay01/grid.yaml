# Issue 13's grid on the `lunarlander` preset as it is (discount 0.99, the last 2,000 games) with
# the learning rate decayed to a tenth over the run (0.005 x 0.1^(step / 30,000); 0.0006 in the
# final window). Why: from ~10,000 steps a run is a steady state whose greedy policy moves
# between checkpoints that fly back to the pad and ones that do not (diagnosis.md, session 19);
# the same checkpoint's 20 episodes differ far less than neighbouring checkpoints do. A smaller
# step in the final window keeps neighbouring checkpoints closer. Tried before only beside 20
# decisions a training step (six runs: 197.7 on average, not established) and on older settings
# (1 seed). 8 episodes an evaluation. l^g + l^c first (--variants lg-lc); LunarLander-v3 as
# gymnasium ships it, rewards unscaled, 30,000 training steps. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-lrdecay01/grid.yaml \
#       --jobs 3 --variants lg-lc --out docs/results/lunarlander-solved/grid-lrdecay01
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-lrdecay01
base: lunarlander
seeds: 3
set:
  training_steps: 30000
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
