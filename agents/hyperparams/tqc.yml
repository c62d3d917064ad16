# TQC (sb3-contrib; Kuznetsov et al. 2020, arXiv:2005.04269) per env id, rl-baselines3-zoo format: SAC with
# distributional critics whose highest quantiles are dropped against overestimation. The settings are sac.yml's;
# n_quantiles 25, n_critics 2 and two quantiles dropped per critic are the paper's and sb3-contrib's defaults.
trailer_gym/TrailerSpeed-v0: &trailer_speed
  n_envs: 8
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
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=[256, 256], n_quantiles=25, n_critics=2)"

trailer_gym/TrailerHitchDamper-v0: &hitch_damper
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
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=[256, 256], n_quantiles=25, n_critics=2)"

trailer_gym/SuitcaseSpeed-v0: *trailer_speed  # sac.yml gives the suitcase the same settings

# the realistic variants (docs/model.md#realistic-variants): the same settings as their v0 task
trailer_gym/TrailerSpeedRealistic-v0: *trailer_speed
trailer_gym/TrailerHitchDamperRealistic-v0: *hitch_damper
trailer_gym/SuitcaseSpeedRealistic-v0: *trailer_speed
