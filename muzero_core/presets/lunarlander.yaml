# LunarLander-v3 (gymnasium 1.x; the paper used v2): the settings tuned to land, each deviation
# from the paper's (`paper-lunarlander`, which the paper grids run on) with why it is there.
# Evidence: docs/results/lunarlander-solved/ (diagnosis.md, its ablation table and grids; 3 seeds
# a setting, so no single change is established by the tests there). Without the last two
# (discount 0.99, 2,000 games) these raised the final 10 % of 30,000 steps on every seed of both
# variants: l^g + l^c 151.8 ± 39.9 against the paper's settings' 94.8 ± 92.3, MuZero 28.0 ± 107.1
# against -50.3 ± 43.8; with them, see grid-discount099-replay2000/ there. They do not yet reach
# the 200 that counts as solved on every seed.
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
