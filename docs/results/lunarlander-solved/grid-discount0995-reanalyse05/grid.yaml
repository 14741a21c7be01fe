# Issue 13's grid on the `lunarlander` preset with discount 0.995 a decision (grid-discount0995/:
# 202.2 +- 23.1 over 6 seeds, 4 of 6 at 200) and half of all searched positions spent refreshing
# stored games (reanalyze_fraction 0.5 instead of 0.25: reanalysed positions up to as many as the
# played ones, instead of a third). Why: with the target network the value targets are fresh, but
# the policy targets are the visit counts of the search that played or last reanalysed a game:
# ~8,400 training steps old on average at the end of grid-discount0995/'s runs (target_age in
# metrics.csv), a policy far weaker than the one being trained. (An earlier screen of 0.5, before
# the repeat, the held actor and the target network, was lower on 2 of 3 seeds.) 8 episodes an
# evaluation. l^g + l^c first (--variants lg-lc); LunarLander-v3 as gymnasium ships it, rewards
# unscaled, 30,000 training steps. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-discount0995-reanalyse05/grid.yaml \
#       --jobs 3 --variants lg-lc --out docs/results/lunarlander-solved/grid-discount0995-reanalyse05
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-discount0995-reanalyse05
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  discount: 0.995
  reanalyze_fraction: 0.5
  eval_episodes: 8
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
