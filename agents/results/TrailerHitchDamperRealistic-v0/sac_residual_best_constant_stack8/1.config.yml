env_id: trailer_gym/TrailerHitchDamperRealistic-v0
controller: sac_residual_best_constant_stack8
run_seed: 1
episodes: 100
first_seed: 20000
last_seed: 20099
spec: sac_residual_best_constant_stack8=runs/sweeps/dmpreal_sac_res_bc_stack8_105k/runs/sac_TrailerHitchDamperRealistic-v0_s1
kind: agent
knows: 'the observation + what its base best_constant knows (the nominal vehicle:
  one c1 tuned on training seeds 0-31 (protocol.TUNING_SEEDS), domain randomisation
  off): a residual policy, seeing its latest 8 observations side by side (frame_stack)'
env_kwargs: {}
label: sac_residual_best_constant_stack8
model: runs/sweeps/dmpreal_sac_res_bc_stack8_105k/runs/sac_TrailerHitchDamperRealistic-v0_s1
trained_config:
  env_id: trailer_gym/TrailerHitchDamperRealistic-v0
  algo: sac
  seed: 1
  vec: native
  n_timesteps: 105000
  n_envs: 8
  eval_freq: 15000
  eval_episodes: 16
  eval_seed: 10000
  checkpoint_freq: 1000000
  resume: null
  hyperparams:
    n_envs: 8
    n_timesteps: 105000
    policy: MlpPolicy
    normalize: '{''norm_obs'': True, ''norm_reward'': True}'
    learning_rate: 0.0005
    buffer_size: 200000
    batch_size: 256
    learning_starts: 2000
    gamma: 0.99
    tau: 0.01
    train_freq: 1
    gradient_steps: 2
    ent_coef: auto_0.01
    policy_kwargs: dict(log_std_init=-1.0, net_arch=[256, 256])
    residual: best_constant
    residual_scale: 0.5
    frame_stack: 8
  versions:
    trailer_gym: 0.1.0
    stable_baselines3: 2.9.2
    torch: 2.13.0+cpu
    gymnasium: 1.4.0
    python: 3.11.7
