# Issue 13's second goal on the `lunarlander` preset as it is now (discount 0.99, the last 2,000
# games, importance weights at beta 0.4, 8 greedy episodes an evaluation): the paper's
# LunarLander numbers for l^g + l^c and pre, on the variant its reference code ran (fixed
# terrain, no engine dispersion, random initial push, rewards / 3, 700 frames:
# muzero_core/reference_lunarlander.py). ../reference-variant/ ran the same grid on an earlier
# preset (discount 0.999, 500 games, beta 1). The paper's table is on the original scale
# (docs/results/reference-lunarlander.md, "Which scale"): l^g + l^c 100.46, pre 104.99; this
# grid's eval.csv and eval_reference.csv hold the agent's 1/3 scale, so multiply by 3 before
# comparing. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/reference-variant-beta04/grid.yaml \
#       --jobs 3 --out docs/results/lunarlander-solved/reference-variant-beta04
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-reference-variant-beta04
base: lunarlander
seeds: 3
set:
  env_variant: reference-deterministic
  training_steps: 30000  # the pretrained variant adds its 5,000 below
  # the reference's protocol beside the greedy one (as paper-lunarlander-reference): one
  # greedy-with-root-noise episode every 100 training steps, in eval_reference.csv
  reference_eval_interval: 100
variants:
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
