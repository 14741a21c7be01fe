# LunarLander-v3 (gymnasium 1.x; the paper used v2): the settings tuned to land, each deviation
# from the paper's (`paper-lunarlander`, which the paper grids run on) with why it is there.
# Evidence: docs/results/lunarlander-solved/ (diagnosis.md, its ablation table and grids; 3 seeds
# a setting, so no single change is established by the tests there). Without the last three
# (discount 0.99, 2,000 games, importance weights at beta 0.4) these raised the final 10 % of
# 30,000 steps on every seed of both variants: l^g + l^c 151.8 +- 39.9 against the paper's
# settings' 94.8 +- 92.3, MuZero 28.0 +- 107.1 against -50.3 +- 43.8. With all of them (the grid
# grid-beta04/ there) l^g + l^c ends at 200 or more on each of its 6 seeds (208.9, 221.6, 202.1,
# 236.7, 240.1, 248.2), and MuZero beside it at 196.3, 221.8, 213.5, 236.9, 50.3, 129.7.
# On the reference code's variant (env_variant: reference-deterministic, grid
# reference-variant-beta04/ there) the final 500 steps read l^g + l^c 273.9 and pre 240.2 in the
# paper's scale and protocol (3 seeds each; the paper: 100.46 and 104.99).
base: paper-lunarlander
# one decision every 4 frames (their rewards summed): deciding every frame, the lander descended
# for ~600 moves and a landing paid ~160 (fuel), below 200 even when it landed; with 4 frames it
# lands in 335-477 frames, 215-258 a landing
action_repeat: 4
# 4x the samples per training step: every seed first reached 200 earlier (4,000-18,000 steps
# against 10,000-28,000) and the seeds' spread of the final 10 % halved (49.7 against 92.3)
batch_size: 256
# the actor held to 10 decisions (40 frames) per training step, and the last 500 games kept:
# playing freely with the repeat it made ~135 decisions a step, starved the learner of CPU and
# left a replay window of ~3,000 steps; held, the targets are ~2,100 steps old and a run is ~3x
# cheaper (13-16 minutes here, two side by side on 2 cores)
train_steps_per_env_step: 0.1
# the last 2,000 games (not the 500 first chosen with the held actor): with the target network
# the value targets no longer age with the window, and a longer one keeps the crash games the
# actors still play (18-55 % of the newest games at the end) to learn their values from; with
# discount 0.99 below, every seed's final 10 % rose over 500 games (162.3, 156.4, 203.5 against
# 147.4, 114.2, 193.7; 3 seeds, not established)
replay_buffer_size: 2000
# value targets bootstrap from a target network (the learner's weights, copied every 100 steps)
# 10 steps ahead, instead of 30 steps ahead from the search values stored when the game was
# played (~2,100 training steps old): 3-seed mean 161.5 against 110.2 without both changes
target_network_interval: 100
td_steps: 10
# 0.99 a decision (the paper: 0.999): the +100 of a landing comes only once the lander is at rest,
# ~7 decisions after its last engine impulse; at 0.999 waiting 50 decisions more cost 5 % of it,
# and the final checkpoints sat on the pad firing until the time limit in 18 of 60 episodes (the
# actors' newest games at the end: 15-49 %); at 0.99 (40 %) in 2 of 60 (4-6 %)
discount: 0.99
# importance weights (N P(i))^-beta of prioritised replay at beta 0.4 (the paper: 1). Positions
# are drawn in proportion to |v^0 - z|^0.5; with beta 1 the weights undo that in expectation and
# the gradient is the uniform one, noisier; at 0.4 the positions with large value errors (the
# touchdowns and crashes) weigh more. l^g + l^c's final 10 % over 6 seeds: 226.3 +- 18.4, every
# seed at 200 or more, against the six runs at beta 1, 180.4 +- 18.5: p = 0.004 (exact two-sided
# permutation test; 0.009 after Holm). The final checkpoints' values, high above the ground,
# tell games that will touch down over the pad from those that will not by 29-37 on five of the
# six (their returns by 24-59); a beta 1 grid's (with a decaying learning rate) by 8-25 (returns
# 55-71)
priority_beta: 0.4
# 8 greedy episodes an evaluation instead of 4: half the variance the episodes add to the final
# window's 7 evaluations (with 4, one seed's criterion carried a standard error of ~15-40 from
# the evaluation alone)
eval_episodes: 8
