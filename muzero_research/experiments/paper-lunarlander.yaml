# The paper's LunarLander experiment on gymnasium's LunarLander-v3 (the paper used v2):
# the five variants of the paper's LunarLander table (MuZero, l^g, l^c, l^g + l^c, l^g + l^c pre)
# x 3 seeds, 30,000 training steps each. The half-weight variants of paper-cartpole.yaml can be
# added here as they are written there.
# Format: see paper-cartpole.yaml.
name: paper-lunarlander
base: paper-lunarlander  # the paper's Table I settings for LunarLander
seeds: 3
set:
  training_steps: 30000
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
