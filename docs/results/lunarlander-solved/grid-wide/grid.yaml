# Issue 13's grid on the `lunarlander` preset with a wider network: 128-unit layers and a
# 16-number hidden state (the preset: the paper's 64 and 10). The wider network was screened once
# before (`wide` in ../ablation.yaml), on the paper's settings before the repeat, the 4x batch,
# the target network and discount 0.99; the crashes that are left come from tilted touchdowns
# that the network misjudges. Evaluated on 8 episodes instead of 4 (less noise in the window).
# MuZero and l^g + l^c on LunarLander-v3 as gymnasium ships it, rewards unscaled, 3 seeds,
# 30,000 training steps. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-wide/grid.yaml \
#       --jobs 3 --out docs/results/lunarlander-solved/grid-wide
# (--variants lg-lc first, to read l^g + l^c before MuZero runs). Format:
# muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-wide
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  hidden: [128]
  state_dim: 16
  eval_episodes: 8
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
