# Issue 13's grid on the `lunarlander` preset with discount 0.995 a decision (grid-discount0995/:
# 202.2 +- 23.1 over 6 seeds, 4 of 6 at 200) and 512 samples a training step instead of 256. Why:
# the checkpoints of one run, each on the same 20 greedy episodes, swing by ~100 from one
# thousand steps to the next late in a run, and the greedy moves are close calls (16-24 % won by
# 2-3 of 50 simulations); the 4x batch (64 -> 256) halved the seeds' spread and brought the first
# 200 earlier on every seed, so a 2x batch again is the next step against gradient noise.
# 8 episodes an evaluation. l^g + l^c first (--variants lg-lc); LunarLander-v3 as gymnasium ships
# it, rewards unscaled, 30,000 training steps. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-discount0995-batch512/grid.yaml \
#       --jobs 3 --variants lg-lc --out docs/results/lunarlander-solved/grid-discount0995-batch512
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-discount0995-batch512
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  discount: 0.995
  batch_size: 512
  eval_episodes: 8
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
