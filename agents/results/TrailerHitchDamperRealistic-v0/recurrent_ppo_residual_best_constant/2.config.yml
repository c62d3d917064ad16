env_id: trailer_gym/TrailerHitchDamperRealistic-v0
controller: recurrent_ppo_residual_best_constant
run_seed: 2
episodes: 100
first_seed: 20000
last_seed: 20099
spec: recurrent_ppo_residual_best_constant=runs/sweeps/dampreal_rppo_res_bc/runs/recurrent_ppo_TrailerHitchDamperRealistic-v0_s2
kind: agent
knows: 'the observation + what its base best_constant knows (the nominal vehicle:
  one c1 tuned on training seeds 0-31 (protocol.TUNING_SEEDS), domain randomisation
  off): a residual policy'
env_kwargs: {}
label: recurrent_ppo_residual_best_constant
model: runs/sweeps/dampreal_rppo_res_bc/runs/recurrent_ppo_TrailerHitchDamperRealistic-v0_s2
trained_config:
  env_id: trailer_gym/TrailerHitchDamperRealistic-v0
  algo: recurrent_ppo
  seed: 2
  vec: native
  n_timesteps: 200000
  n_envs: 8
  eval_freq: 25000
  eval_episodes: 64
  eval_seed: 10000
  checkpoint_freq: 50000
  resume: null
  hyperparams:
    n_envs: 8
    n_timesteps: 200000
    policy: MlpLstmPolicy
    normalize: '{''norm_obs'': True, ''norm_reward'': True}'
    n_steps: 256
    batch_size: 256
    n_epochs: 10
    gamma: 0.98
    gae_lambda: 0.95
    learning_rate: 0.0003
    clip_range: 0.2
    ent_coef: 0.0
    max_grad_norm: 0.5
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[64], vf=[64]), lstm_hidden_size=64,
      enable_critic_lstm=True)
    residual: best_constant
    residual_scale: 0.5
  versions:
    trailer_gym: 0.1.0
    stable_baselines3: 2.9.2
    torch: 2.13.0+cpu
    gymnasium: 1.4.0
    python: 3.11.7
