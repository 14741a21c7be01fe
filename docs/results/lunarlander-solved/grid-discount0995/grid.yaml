# Issue 13's grid on the `lunarlander` preset with discount 0.995 a decision instead of 0.99.
# The greedy final checkpoints that touch down on the pad crash 5 % of the time, those that touch
# down off it 31 % (30 final checkpoints, 20 episodes each, outcomes.jsonl), and the checkpoints'
# share of touchdowns on the pad goes with their mean return (r = 0.87). At 0.99 flying back to
# the pad costs the discount of the +100 (35 decisions more: ~23 of it) about as much as it wins
# (the distance term of the shaping, ~40 x 0.5 for 0.4 off, and the crash risk off the pad); at
# 0.995 the same delay costs ~14. Resting on the pad with the engines firing (the reason for
# 0.99: at 0.999 waiting 50 decisions more cost 5 % of the +100) costs 22 % at 0.995 (40 % at
# 0.99). Evaluated on 8 episodes instead of 4 (less noise in the window). MuZero and l^g + l^c on
# LunarLander-v3 as gymnasium ships it, rewards unscaled, 6 seeds (0-2 first with `seeds: 3`,
# then 3-5 with `seeds: 6`: the finished runs are skipped), 30,000 training steps. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-discount0995/grid.yaml \
#       --jobs 3 --out docs/results/lunarlander-solved/grid-discount0995
# (--variants lg-lc first, to read l^g + l^c before MuZero runs). Format:
# muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-discount0995
base: lunarlander
seeds: 6
set:
  training_steps: 30000
  discount: 0.995
  eval_episodes: 8
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
