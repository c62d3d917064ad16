env_id: trailer_gym/TrailerSpeedRealistic-v0
algo: sac
seed: 6
vec: native
n_timesteps: 100000
n_envs: 8
eval_freq: 12500
eval_episodes: 16
eval_seed: 10000
checkpoint_freq: 1000000
resume: null
hyperparams:
  n_envs: 8
  n_timesteps: 100000
  policy: MlpPolicy
  normalize: '{''norm_obs'': True, ''norm_reward'': False}'
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto
  policy_kwargs: dict(log_std_init=-1.0, net_arch=[256, 256])
  residual: sway_control
  residual_scale: 0.5
  frame_stack: 8
versions:
  trailer_gym: 0.1.0
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  python: 3.11.7
