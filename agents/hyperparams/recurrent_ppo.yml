# RecurrentPPO (sb3-contrib, LSTM policy) per env id, rl-baselines3-zoo format: for the sensor-only realistic
# variants, where the noisy, lagged sensors hide part of the state, and for SuitcaseSpeed-v0, whose observation
# does not say whether the bump has passed. Settings as ppo.yml's, plus the LSTM.
trailer_gym/TrailerSpeedRealistic-v0: &trailer_speed
  n_envs: 8
  n_timesteps: !!float 2e5
  policy: 'MlpLstmPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64], vf=[64]), lstm_hidden_size=64, enable_critic_lstm=True)"

trailer_gym/TrailerSpeed-v0: *trailer_speed

trailer_gym/SuitcaseSpeedRealistic-v0: &suitcase
  n_envs: 8
  n_timesteps: !!float 1e5
  policy: 'MlpLstmPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64], vf=[64]), lstm_hidden_size=64, enable_critic_lstm=True)"

trailer_gym/SuitcaseSpeed-v0: *suitcase  # with the odometer (observe_distance) a policy with memory knows the bump has passed

trailer_gym/TrailerHitchDamperRealistic-v0:  # ppo.yml's damper settings, plus the LSTM
  n_envs: 8
  n_timesteps: !!float 2e5
  policy: 'MlpLstmPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64], vf=[64]), lstm_hidden_size=64, enable_critic_lstm=True)"
