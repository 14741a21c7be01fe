# The paper's LunarLander table on the LunarLander its reference code ran, at that code's data
# budget: the five variants (MuZero, l^g, l^c, l^g + l^c, l^g + l^c pre) x 5 seeds. What the
# reference ran and how each number below was found: docs/results/reference-lunarlander.md.
#
# Rewards: the variant divides them by 3, as the reference did, so eval.csv and
# eval_reference.csv (and the results/ and results-reference/ folders) hold the 1/3 scale the
# agent saw. The paper's table and curves are on the original scale (its plotting scripts
# multiplied by 3 again): multiply this grid's rewards by 3 before comparing with the paper.
# Format: see paper-cartpole.yaml.
name: paper-lunarlander-reference
base: paper-lunarlander  # the paper's Table I settings for LunarLander
seeds: 5
set:
  # pikaju/muzero-g src/games/lunarlander.py: DeterministicLunarLander (fixed terrain, no engine
  # dispersion, random initial push, no wind), reward / 3, max_moves 700
  env_variant: reference-deterministic
  training_steps: 30000  # the paper's Table I (the pretrained variant adds its 5,000 below)
  # the reference's one self-play worker (num_workers 1) with ratio None and no delays: free
  # running. Its author's own LunarLander checkpoint with that config (muzero-general 77a73f1,
  # results/lunarlander/model.checkpoint) stopped at 171,959 training steps after 365,621 played
  # steps, 0.47 training steps per env step; the config's comment puts the ratio at 0.8 -> 0.4
  # over the first 250 games. 0.5: about 60,000 env steps in 30,000 training steps (plausible
  # range 0.2 - 1.0, i.e. 30,000 - 150,000 env steps).
  train_steps_per_env_step: 0.5
  num_envs: 1  # num_workers 1: one game at a time
  # the reference's test worker played one greedy-with-root-noise episode after another beside
  # training: at ~280 moves a game and 0.5 steps per move, one episode per ~140 training steps
  reference_eval_interval: 100
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg
    label: l^g
    group: reconstruction
    weight: 1.0
    set: {reconstruction_weight: 1.0}
  - name: lc
    label: l^c
    group: consistency
    weight: 1.0
    set: {consistency_weight: 1.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
  - name: lg-lc-pre
    label: l^g + l^c pre
    group: pretrained
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0, pretrain_steps: 5000}
