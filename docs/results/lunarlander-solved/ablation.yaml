# The screens of diagnosis.md as one ablation table, made by
#   .venv/bin/python muzero_research/scripts/compare_grids.py --ablation docs/results/lunarlander-solved/ablation.yaml
# Each row: a setting, its runs (seed -> run folder, relative to this file), and the row it changes
# (`against`), compared on the seeds both have. l^g + l^c (both weights 1) unless named;
# 30,000 training steps; the criterion's window (the final 10 %: evaluations at >= 27,000 steps).
# Runs stopped early (diagnosis.md) are not here.
window: 3000
rows:
  - name: preset
    change: "`lunarlander` preset (= `paper-lunarlander`, the paper's settings)"
    runs: {0: ../experiments/paper-lunarlander-fixed/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: ../experiments/paper-lunarlander-fixed/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: ../experiments/paper-lunarlander-fixed/runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: wide
    against: preset
    change: "hidden=[128] state_dim=16"
    runs: {0: ../experiments/lunarlander-screen/wide, 1: ../experiments/lunarlander-screen/wide-seed1, 2: ../experiments/lunarlander-screen/wide-seed2}
  - name: lrdecay-replay500
    against: preset
    change: "lr_decay_rate=0.1 lr_decay_steps=30000 replay_buffer_size=500"
    runs: {0: ../experiments/lunarlander-screen/lrdecay-replay500}
  - name: lrdecay-replay500-wide
    against: lrdecay-replay500
    change: "hidden=[128] state_dim=16"
    runs: {0: ../experiments/lunarlander-screen/lrdecay-replay500-wide}
  - name: wide-lrdecay002
    against: lrdecay-replay500-wide
    change: "lr_decay_rate=0.02"
    runs: {0: ../experiments/lunarlander-screen/wide-lrdecay002}
  - name: batch256
    against: preset
    change: "batch_size=256"
    runs: {0: ../experiments/lunarlander-screen/batch256-seed0, 1: ../experiments/lunarlander-screen/batch256-seed1, 2: ../experiments/lunarlander-screen/batch256-seed2}
  - name: batch256-sims100
    against: batch256
    change: "num_simulations=100"
    runs: {0: ../experiments/lunarlander-screen/batch256-sims100-seed0, 1: ../experiments/lunarlander-screen/batch256-sims100-seed1}
  - name: batch256-reanalyse05
    against: batch256
    change: "reanalyze_fraction=0.5"
    runs: {0: ../experiments/lunarlander-screen/batch256-reanalyse05-seed0, 1: ../experiments/lunarlander-screen/batch256-reanalyse05-seed1, 2: ../experiments/lunarlander-screen/batch256-reanalyse05-seed2}
  - name: batch256-lrdecay03
    against: batch256
    change: "lr_decay_rate=0.3 lr_decay_steps=30000"
    runs: {0: ../experiments/lunarlander-screen/batch256-lrdecay03-seed0, 1: ../experiments/lunarlander-screen/batch256-lrdecay03-seed1, 2: ../experiments/lunarlander-screen/batch256-lrdecay03-seed2}
  - name: batch256-average0999
    against: batch256
    change: "weights_average_decay=0.999"
    runs: {0: ../experiments/lunarlander-screen/batch256-average0999-seed0}
  - name: batch256-ratio005
    against: batch256
    change: "train_steps_per_env_step=0.05"
    runs: {0: ../experiments/lunarlander-screen/batch256-ratio005-seed0}
  - name: batch256-repeat4
    against: batch256
    change: "action_repeat=4"
    runs: {0: ../experiments/lunarlander-screen/batch256-repeat4-seed0, 1: ../experiments/lunarlander-screen/batch256-repeat4-seed1}
  - name: held repeat
    against: batch256
    change: "action_repeat=4 train_steps_per_env_step=0.1 replay_buffer_size=500"
    runs: {0: ../experiments/lunarlander-screen/batch256-repeat4-ratio01-replay500-seed0, 1: ../experiments/lunarlander-screen/batch256-repeat4-ratio01-replay500-seed1, 2: ../experiments/lunarlander-screen/batch256-repeat4-ratio01-replay500-seed2}
  - name: held-lrdecay01
    against: held repeat
    change: "lr_decay_rate=0.1 lr_decay_steps=30000"
    runs: {0: ../experiments/lunarlander-screen/b256-r4-ratio01-replay500-lrdecay01-seed0}
  - name: held-replay1000
    against: held repeat
    change: "replay_buffer_size=1000"
    runs: {0: ../experiments/lunarlander-screen/b256-r4-ratio01-replay1000-seed0}
  - name: held-sims100
    against: held repeat
    change: "num_simulations=100"
    runs: {0: ../experiments/lunarlander-screen/b256-r4-ratio01-replay500-sims100-seed0, 1: ../experiments/lunarlander-screen/b256-r4-ratio01-replay500-sims100-seed1}
  - name: held-discount0997
    against: held repeat
    change: "discount=0.997"
    runs: {0: ../experiments/lunarlander-screen/b256-r4-ratio01-replay500-discount0997-seed0, 1: ../experiments/lunarlander-screen/b256-r4-ratio01-replay500-discount0997-seed1}
  - name: held-target100
    against: held repeat
    change: "target_network_interval=100 (commit c56b65d: the copy's biases were live)"
    runs: {0: ../experiments/lunarlander-screen/b256-r4-ratio01-replay500-target100-seed0, 1: ../experiments/lunarlander-screen/b256-r4-ratio01-replay500-target100-seed1, 2: ../experiments/lunarlander-screen/b256-r4-ratio01-replay500-target100-seed2}
  - name: held-target100-td10
    against: held-target100
    change: "td_steps=10 (seed 0 on c56b65d, seeds 1-2 on 96534cc, the whole network copied)"
    runs: {0: ../experiments/lunarlander-screen/b256-r4-ratio01-replay500-target100-td10-seed0, 1: ../experiments/lunarlander-screen/b256-r4-ratio01-replay500-target100fixed-td10-seed1, 2: ../experiments/lunarlander-screen/b256-r4-ratio01-replay500-target100fixed-td10-seed2}
  - name: grid l^g + l^c
    against: held-target100-td10
    change: "the same setting again, all seeds on the fixed code (this folder's grid; commits ba15c98 and 6722424, the same training code)"
    runs: {0: runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: grid l^g + l^c, against the preset
    against: preset
    change: "batch_size=256 action_repeat=4 train_steps_per_env_step=0.1 replay_buffer_size=500 target_network_interval=100 td_steps=10"
    runs: {0: runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: preset, MuZero
    change: "`lunarlander` preset, both weights 0"
    runs: {0: ../experiments/paper-lunarlander-fixed/runs/default/LunarLander-v3/lr0.0/seed0, 1: ../experiments/paper-lunarlander-fixed/runs/default/LunarLander-v3/lr0.0/seed1, 2: ../experiments/paper-lunarlander-fixed/runs/default/LunarLander-v3/lr0.0/seed2}
  - name: grid MuZero
    against: preset, MuZero
    change: "as `grid l^g + l^c, against the preset`, both weights 0"
    runs: {0: runs/default/LunarLander-v3/lr0.0/seed0, 1: runs/default/LunarLander-v3/lr0.0/seed1, 2: runs/default/LunarLander-v3/lr0.0/seed2}
  - name: grid + history8
    against: grid l^g + l^c
    change: "observation_history=8 (the last 8 decisions' observations and actions in each observation; commit 88651fa)"
    runs: {0: ../experiments/lunarlander-screen/lunarlander-history8-seed0, 1: ../experiments/lunarlander-screen/lunarlander-history8-seed1, 2: ../experiments/lunarlander-screen/lunarlander-history8-seed2}
  - name: grid + discount 0.99
    against: grid l^g + l^c
    change: "discount=0.99 (commit 6a3f25c; the +100 of going to sleep on the pad is worth waiting for only when a delay costs: at 0.999 a decision, resting 50 decisions longer costs 5 %, at 0.99 40 %)"
    runs: {0: ../experiments/lunarlander-screen/lunarlander-discount099-seed0, 1: ../experiments/lunarlander-screen/lunarlander-discount099-seed1, 2: ../experiments/lunarlander-screen/lunarlander-discount099-seed2}
  - name: grid + 2000 games
    against: grid l^g + l^c
    change: "replay_buffer_size=2000 (commit a8783b0; with the target network the value targets no longer age with the window, and a longer one keeps more of the crash games)"
    runs: {0: ../experiments/lunarlander-screen/lunarlander-replay2000-full-seed0, 1: ../experiments/lunarlander-screen/lunarlander-replay2000-full-seed1, 2: ../experiments/lunarlander-screen/lunarlander-replay2000-full-seed2}
  - name: grid + discount 0.99 + 2000 games
    against: grid l^g + l^c
    change: "discount=0.99 replay_buffer_size=2000 (commit ad1cf76, the training code of a8783b0; the two together, now in the preset)"
    runs: {0: ../experiments/lunarlander-screen/lunarlander-discount099-replay2000-seed0, 1: ../experiments/lunarlander-screen/lunarlander-discount099-replay2000-seed1, 2: ../experiments/lunarlander-screen/lunarlander-discount099-replay2000-seed2}
  - name: discount 0.99 + 2000 games, against discount 0.99
    against: grid + discount 0.99
    change: "replay_buffer_size=2000"
    runs: {0: ../experiments/lunarlander-screen/lunarlander-discount099-replay2000-seed0, 1: ../experiments/lunarlander-screen/lunarlander-discount099-replay2000-seed1, 2: ../experiments/lunarlander-screen/lunarlander-discount099-replay2000-seed2}
  - name: new grid l^g + l^c
    against: grid + discount 0.99 + 2000 games
    change: "the same setting again, on the preset that now holds it (grid-discount099-replay2000/, muzero experiment)"
    runs: {0: grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: new grid l^g + l^c, against the old grid
    against: grid l^g + l^c
    change: "discount=0.99 replay_buffer_size=2000"
    runs: {0: grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-discount099-replay2000/runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: new grid MuZero
    against: grid MuZero
    change: "discount=0.99 replay_buffer_size=2000, both weights 0"
    runs: {0: grid-discount099-replay2000/runs/default/LunarLander-v3/lr0.0/seed0, 1: grid-discount099-replay2000/runs/default/LunarLander-v3/lr0.0/seed1, 2: grid-discount099-replay2000/runs/default/LunarLander-v3/lr0.0/seed2}
  - name: new grid + 20 decisions a step
    against: new grid l^g + l^c
    change: "train_steps_per_env_step=0.05 (commit f6de710; the actor held to 20 decisions per training step instead of 10: twice the fresh games for the same training steps)"
    runs: {0: ../experiments/lunarlander-screen/lunarlander-ratio005-seed0, 1: ../experiments/lunarlander-screen/lunarlander-ratio005-seed1, 2: ../experiments/lunarlander-screen/lunarlander-ratio005-seed2}
  - name: new grid + 20 decisions a step, again
    against: new grid l^g + l^c
    change: "the same setting again (grid-ratio005/, muzero experiment --variants lg-lc; commit f6de710)"
    runs: {0: grid-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: 20 decisions a step + lr decay
    against: new grid + 20 decisions a step
    change: "lr_decay_rate=0.1 lr_decay_steps=30000 (commit f6de710; the learning rate decayed to a tenth over the run, 0.005 x 0.1^(step / 30,000))"
    runs: {0: ../experiments/lunarlander-screen/lunarlander-ratio005-lrdecay01-seed0, 1: ../experiments/lunarlander-screen/lunarlander-ratio005-lrdecay01-seed1, 2: ../experiments/lunarlander-screen/lunarlander-ratio005-lrdecay01-seed2}
  - name: 20 decisions a step + lr decay, against the new grid
    against: new grid l^g + l^c
    change: "train_steps_per_env_step=0.05 lr_decay_rate=0.1 lr_decay_steps=30000"
    runs: {0: ../experiments/lunarlander-screen/lunarlander-ratio005-lrdecay01-seed0, 1: ../experiments/lunarlander-screen/lunarlander-ratio005-lrdecay01-seed1, 2: ../experiments/lunarlander-screen/lunarlander-ratio005-lrdecay01-seed2}
  - name: 20 decisions a step + lr decay, again
    against: 20 decisions a step + lr decay
    change: "the same setting again (grid-ratio005-lrdecay01/, muzero experiment --variants lg-lc; commit f6de710)"
    runs: {0: grid-ratio005-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-ratio005-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-ratio005-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: new grid + temperature 0.1 from 15,000
    against: new grid l^g + l^c
    change: "visit_softmax_temperatures=[[0, 0.35], [15000, 0.1]] (commit f6de710; the actors draw from the visits at 0.1 in the second half, closer to the greedy search)"
    runs: {0: ../experiments/lunarlander-screen/lunarlander-temp01-seed0, 1: ../experiments/lunarlander-screen/lunarlander-temp01-seed1, 2: ../experiments/lunarlander-screen/lunarlander-temp01-seed2}
  - name: 20 a step + lr decay + temperature 0.1 from 15,000
    against: 20 decisions a step + lr decay
    change: "visit_softmax_temperatures=[[0, 0.35], [15000, 0.1]] eval_episodes=8 (grid-late-greedy/, muzero experiment --variants lg-lc; commit 8b2940f; 8 episodes an evaluation instead of 4)"
    runs: {0: grid-late-greedy/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-late-greedy/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-late-greedy/runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: new grid + wider network
    against: new grid l^g + l^c
    change: "hidden=[128] state_dim=16 eval_episodes=8 (grid-wide/, muzero experiment --variants lg-lc; commit 8b2940f)"
    runs: {0: grid-wide/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-wide/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-wide/runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: new grid + discount 0.995
    against: new grid l^g + l^c
    change: "discount=0.995 eval_episodes=8 (grid-discount0995/, muzero experiment --variants lg-lc; commit 8b2940f, seeds 6-8 with --seeds 9 in session 19 on ffe1c12, the same training code; seeds 3-8 have no counterpart in the new grid: nine against the preset's six in diagnosis.md, p = 0.68)"
    runs: {0: grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed2, 3: grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed3, 4: grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed4, 5: grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed5, 6: grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed6, 7: grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed7, 8: grid-discount0995/runs/hybrid/LunarLander-v3/lr1.0/seed8}
  - name: discount 0.995 + 20 decisions a step
    against: new grid + discount 0.995
    change: "train_steps_per_env_step=0.05 (grid-discount0995-ratio005/, muzero experiment --variants lg-lc; commit 808a6ee, the training code of 8b2940f; the two that came closest, together)"
    runs: {0: grid-discount0995-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-discount0995-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-discount0995-ratio005/runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: discount 0.995 + 200 simulations for the evaluations
    against: new grid + discount 0.995
    change: "eval_simulations=200 (grid-discount0995-eval200/, muzero experiment --variants lg-lc; commit 7f06633; the greedy evaluations search 200 simulations a move, the actors and reanalysis 50: training as in grid-discount0995/)"
    runs: {0: grid-discount0995-eval200/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-discount0995-eval200/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-discount0995-eval200/runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: discount 0.995, MuZero
    against: new grid MuZero
    change: "discount=0.995 eval_episodes=8, both weights 0 (grid-discount0995/, muzero experiment --variants muzero --seeds 3; commit ed5419c, the training code of 8b2940f)"
    runs: {0: grid-discount0995/runs/default/LunarLander-v3/lr0.0/seed0, 1: grid-discount0995/runs/default/LunarLander-v3/lr0.0/seed1, 2: grid-discount0995/runs/default/LunarLander-v3/lr0.0/seed2}
  - name: discount 0.995 + half the search on reanalysis
    against: new grid + discount 0.995
    change: "reanalyze_fraction=0.5 (grid-discount0995-reanalyse05/, muzero experiment --variants lg-lc; commit ffe1c12, the training code of 8b2940f; reanalysed positions up to as many as the played ones, for fresher policy targets: their mean age at the end 5,914-6,788 training steps against 8,429-9,439)"
    runs: {0: grid-discount0995-reanalyse05/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-discount0995-reanalyse05/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-discount0995-reanalyse05/runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: new grid + importance weights at beta 0.4
    against: new grid l^g + l^c
    change: "priority_beta=0.4 eval_episodes=8 (grid-beta04/, muzero experiment --variants lg-lc; commit 6f85a1c, the training code of 8b2940f; with beta 1 the importance weights undo the prioritisation in expectation, at 0.4 the positions with large value errors weigh more; now in the preset; seeds 3-5 with --seeds 6, no counterpart in the new grid: six against the preset's six at beta 1 in diagnosis.md, p = 0.004)"
    runs: {0: grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed2, 3: grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed3, 4: grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed4, 5: grid-beta04/runs/hybrid/LunarLander-v3/lr1.0/seed5}
  - name: new grid + lr decay
    against: new grid l^g + l^c
    change: "lr_decay_rate=0.1 lr_decay_steps=30000 eval_episodes=8 (grid-lrdecay01/, muzero experiment --variants lg-lc; commit 6f85a1c, the training code of 8b2940f; the learning rate decayed to a tenth over the run, without the 20 decisions a step it was tried beside in session 16)"
    runs: {0: grid-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed0, 1: grid-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed1, 2: grid-lrdecay01/runs/hybrid/LunarLander-v3/lr1.0/seed2}
  - name: new grid MuZero + importance weights at beta 0.4
    against: new grid MuZero
    change: "priority_beta=0.4 eval_episodes=8, both weights 0 (grid-beta04/, muzero experiment --variants muzero; commit f6e87af, the training code of 8b2940f; the preset as it is now; seeds 3-5 with --seeds 6 in session 22, commit 6aad089: the learner's Adam fused, the same update to 7e-7; no counterpart in the new grid)"
    runs: {0: grid-beta04/runs/default/LunarLander-v3/lr0.0/seed0, 1: grid-beta04/runs/default/LunarLander-v3/lr0.0/seed1, 2: grid-beta04/runs/default/LunarLander-v3/lr0.0/seed2, 3: grid-beta04/runs/default/LunarLander-v3/lr0.0/seed3, 4: grid-beta04/runs/default/LunarLander-v3/lr0.0/seed4, 5: grid-beta04/runs/default/LunarLander-v3/lr0.0/seed5}
