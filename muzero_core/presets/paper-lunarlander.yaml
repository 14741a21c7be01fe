# LunarLander-v3 (gymnasium 1.x; the paper used v2) with the paper's settings (Table I), kept
# as they were: the paper grids (muzero experiment paper-lunarlander, paper-lunarlander-reference)
# run on this preset. `lunarlander` is the one that is tuned to land.
env_id: LunarLander-v3
state_dim: 10
hidden: [64]
reward_support_size: 10
value_support_size: 25
max_abs_return: 400.0
num_simulations: 50
discount: 0.999
pb_c_init: 1.25
pb_c_base: 19652.0
dirichlet_alpha: 0.25
exploration_fraction: 0.25
visit_softmax_temperatures: [[0, 0.35]]
training_steps: 30000
batch_size: 64
unroll_steps: 10
td_steps: 30
lr_init: 0.005
lr_decay_rate: 1.0
lr_decay_steps: 1000
weight_decay: 0.0001
value_loss_weight: 1.0
reconstruction_weight: 0.0
consistency_weight: 0.0
pretrain_steps: 0
replay_buffer_size: 2000
priority_alpha: 0.5
priority_beta: 1.0
min_replay_positions: 2000
num_envs: 32
train_steps_per_env_step: 0.0
rate_limit_slack: 100.0
reanalyze: true
reanalyze_fraction: 0.25
eval_interval: 500
eval_episodes: 4
checkpoint_interval: 1000
