# TD3 hyperparameters per env id (rl-baselines3-zoo format). Off-policy: one env, a replay buffer.
trailer_gym/TrailerSpeed-v0:
  n_envs: 1
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 1e-3
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 8
  gradient_steps: 8
  noise_type: 'normal'
  noise_std: 0.2
  policy_kwargs: "dict(net_arch=[256, 256])"

trailer_gym/TrailerHitchDamper-v0:
  n_envs: 1
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 1e-3
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.01
  train_freq: 8
  gradient_steps: 8
  noise_type: 'normal'
  noise_std: 0.2
  policy_kwargs: "dict(net_arch=[256, 256])"

trailer_gym/SuitcaseSpeed-v0:
  n_envs: 1
  n_timesteps: !!float 5e4
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 1e-3
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 8
  gradient_steps: 8
  noise_type: 'normal'
  noise_std: 0.2
  policy_kwargs: "dict(net_arch=[256, 256])"

