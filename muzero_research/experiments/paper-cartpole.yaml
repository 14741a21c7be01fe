# The paper's CartPole-v1 experiment: its 8 variants x 5 seeds, 10,000 training steps each
# (the pretrained variant first pretrains 5,000 steps on l^g + l^c alone).
#
# A grid file has: name, base (a preset or a YAML config file, relative to this file), seeds
# (a count: seeds 0..N-1, or a list), set (config keys for every run) and either variants
# (each: name, label, group, weight, set) or sweep (config key: [values]; the product of all
# keys). A variant's results go to results/<group>/<env_id>/lr<weight>.csv, the paper's layout.
# A variant's own `set` wins over everything but --steps.
name: paper-cartpole
base: cartpole
seeds: 5
set:
  training_steps: 10000
variants:
  - {name: muzero, label: MuZero, group: default, weight: 0.0}
  - name: half-lg
    label: 1/2 l^g
    group: reconstruction
    weight: 0.5
    set: {reconstruction_weight: 0.5}
  - name: lg
    label: l^g
    group: reconstruction
    weight: 1.0
    set: {reconstruction_weight: 1.0}
  - name: half-lc
    label: 1/2 l^c
    group: consistency
    weight: 0.5
    set: {consistency_weight: 0.5}
  - name: lc
    label: l^c
    group: consistency
    weight: 1.0
    set: {consistency_weight: 1.0}
  - name: half-lg-half-lc
    label: 1/2 l^g + 1/2 l^c
    group: hybrid
    weight: 0.5
    set: {reconstruction_weight: 0.5, consistency_weight: 0.5}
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
