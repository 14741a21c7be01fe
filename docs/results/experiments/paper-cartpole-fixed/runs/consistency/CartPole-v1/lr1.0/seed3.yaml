env_id: CartPole-v1
max_episode_steps: 0
env_variant: ''
action_repeat: 1
state_dim: 8
hidden:
- 16
reward_support_size: 5
value_support_size: 20
max_abs_return: 334.0
num_simulations: 50
discount: 0.997
pb_c_init: 1.25
pb_c_base: 19652.0
dirichlet_alpha: 0.25
exploration_fraction: 0.25
visit_softmax_temperatures:
- - 0
  - 1.0
- - 5000
  - 0.5
- - 7500
  - 0.25
training_steps: 10000
batch_size: 128
unroll_steps: 10
td_steps: 50
lr_init: 0.02
lr_decay_rate: 0.9
lr_decay_steps: 1000
weight_decay: 0.0001
value_loss_weight: 1.0
max_grad_norm: 0.0
weights_average_decay: 0.0
device: auto
reconstruction_weight: 0.0
consistency_weight: 1.0
pretrain_steps: 0
replay_buffer_size: 500
replay_max_positions: 0
priority_alpha: 0.5
priority_beta: 1.0
min_replay_positions: 1000
num_envs: 32
train_steps_per_env_step: 0.0
rate_limit_slack: 100.0
reanalyze: true
reanalyze_fraction: 0.25
reanalyze_targets: search
eval_interval: 250
eval_episodes: 4
reference_eval_interval: 0
checkpoint_interval: 1000
seed: 3
