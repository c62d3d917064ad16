# SAC hyperparameters per env id (rl-baselines3-zoo format). Off-policy: a replay buffer filled by n_envs envs.
trailer_gym/TrailerSpeed-v0: &trailer_speed
  n_envs: 8  # as the damper's: one gradient step per four env steps (train_freq 1, gradient_steps 2)
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 1e-3
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  ent_coef: 'auto'
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=[256, 256])"

trailer_gym/TrailerHitchDamper-v0: &hitch_damper  # agents/trained/TrailerHitchDamper-v0 (results label sac_norm_reward)
  n_envs: 8
  n_timesteps: !!float 1.05e5
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True}"  # the rewards are about 0.01 a step
  learning_rate: !!float 5e-4
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  ent_coef: 'auto_0.01'
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=[256, 256])"

trailer_gym/SuitcaseSpeed-v0: &suitcase_speed
  n_envs: 8  # as the damper's: one gradient step per four env steps (train_freq 1, gradient_steps 2)
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 1e-3
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  ent_coef: 'auto'
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=[256, 256])"

# the realistic variants (docs/model.md#realistic-variants): the same settings as their v0 task
trailer_gym/TrailerSpeedRealistic-v0: *trailer_speed
trailer_gym/TrailerHitchDamperRealistic-v0: *hitch_damper
trailer_gym/SuitcaseSpeedRealistic-v0: *suitcase_speed
