# Issue 13's grid on the `lunarlander` preset with the actor held to 20 decisions per training
# step instead of 10 (`train_steps_per_env_step: 0.05`) and the learning rate decayed to a tenth
# over the run (`lr_decay_rate: 0.1`, `lr_decay_steps: 30000`: lr = 0.005 x 0.1^(step / 30,000)).
# The screens lunarlander-ratio005-lrdecay01-seed0/1/2 in ../../experiments/lunarlander-screen/
# are the same l^g + l^c configs, run once before. MuZero and l^g + l^c on LunarLander-v3 as
# gymnasium ships it, rewards unscaled, 3 seeds, 30,000 training steps. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-ratio005-lrdecay01/grid.yaml \
#       --jobs 3 --out docs/results/lunarlander-solved/grid-ratio005-lrdecay01
# (--variants lg-lc first, to read l^g + l^c before MuZero runs). Format:
# muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-ratio005-lrdecay01
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  train_steps_per_env_step: 0.05
  lr_decay_rate: 0.1
  lr_decay_steps: 30000
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
