env_id: LunarLander-v3
max_episode_steps: 0
env_variant: ''
action_repeat: 4
observation_history: 1
state_dim: 10
hidden:
- 64
reward_support_size: 10
value_support_size: 25
max_abs_return: 400.0
num_simulations: 50
discount: 0.99
pb_c_init: 1.25
pb_c_base: 19652.0
dirichlet_alpha: 0.25
exploration_fraction: 0.25
visit_softmax_temperatures:
- - 0
  - 0.35
- - 15000
  - 0.1
training_steps: 30000
batch_size: 256
unroll_steps: 10
td_steps: 10
lr_init: 0.005
lr_decay_rate: 0.1
lr_decay_steps: 30000
weight_decay: 0.0001
value_loss_weight: 1.0
target_network_interval: 100
max_grad_norm: 0.0
weights_average_decay: 0.0
device: auto
reconstruction_weight: 1.0
consistency_weight: 1.0
pretrain_steps: 0
replay_buffer_size: 2000
replay_max_positions: 0
priority_alpha: 0.5
priority_beta: 1.0
min_replay_positions: 2000
num_envs: 32
train_steps_per_env_step: 0.05
rate_limit_slack: 100.0
reanalyze: true
reanalyze_fraction: 0.25
reanalyze_targets: search
eval_interval: 500
eval_episodes: 8
reference_eval_interval: 0
checkpoint_interval: 1000
seed: 2
run_info:
  seed: 2
  started: 2026-12-21T03:36:43+0000
  commit: 8b2940f310bc296d41fe02d43b35d0dbcd27b064
  python: 3.11.7
  cpus: 2
  versions:
    muzero-ssl: 0.1.0
    torch: 2.13.0+cpu
    numpy: 2.4.6
    numba: 0.68.1
    gymnasium: 1.4.0
