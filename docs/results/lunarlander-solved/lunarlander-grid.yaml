# Issue 13's grid: MuZero and l^g + l^c on LunarLander-v3 (as gymnasium ships it, rewards unscaled),
# 3 seeds, 30,000 training steps, on the `lunarlander` preset: the paper's settings plus the
# candidate the screens found (diagnosis.md; the preset's comments say why each key is there). The
# runs here were made with these keys in this file's `set:` before they moved into the preset
# (the same resolved configs). The preset has since moved on (discount 0.99, 2,000 games; its grid:
# grid-discount099-replay2000/): `set:` pins the two keys as they were, so this file still
# resolves to these runs' configs. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/lunarlander-grid.yaml --jobs 2 \
#       --out docs/results/lunarlander-solved
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid
base: lunarlander
seeds: 3
set:
  training_steps: 30000
  discount: 0.999
  replay_buffer_size: 500
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
