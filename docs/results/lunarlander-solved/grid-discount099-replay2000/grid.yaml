# Issue 13's grid on the `lunarlander` preset as it is now: the settings of ../lunarlander-grid.yaml
# plus discount 0.99 and the last 2,000 games (the preset's comments say why; the screens
# lunarlander-discount099-replay2000-seed0/1/2 in ../../experiments/lunarlander-screen/ are the
# same l^g + l^c configs, run once before). MuZero and l^g + l^c on LunarLander-v3 as gymnasium
# ships it, rewards unscaled, 3 seeds, 30,000 training steps. Made with
#   .venv/bin/muzero experiment docs/results/lunarlander-solved/grid-discount099-replay2000/grid.yaml \
#       --jobs 3 --out docs/results/lunarlander-solved/grid-discount099-replay2000
# Format: muzero_research/experiments/paper-cartpole.yaml.
name: lunarlander-grid-discount099-replay2000
base: lunarlander
seeds: 3
set:
  training_steps: 30000
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {reconstruction_weight: 1.0, consistency_weight: 1.0}
