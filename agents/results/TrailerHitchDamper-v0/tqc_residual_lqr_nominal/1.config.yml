env_id: trailer_gym/TrailerHitchDamper-v0
controller: tqc_residual_lqr_nominal
run_seed: 1
episodes: 100
first_seed: 20000
last_seed: 20099
spec: tqc_residual_lqr_nominal=runs/sweeps/dmp_tqc_res_lqrn_105k/runs/tqc_TrailerHitchDamper-v0_s1
kind: agent
knows: 'the observation + what its base lqr_nominal knows (full observation + the
  nominal vehicle (env config''s vehicle): gains designed once): a residual policy'
env_kwargs: {}
label: tqc_residual_lqr_nominal
model: runs/sweeps/dmp_tqc_res_lqrn_105k/runs/tqc_TrailerHitchDamper-v0_s1
trained_config:
  env_id: trailer_gym/TrailerHitchDamper-v0
  algo: tqc
  seed: 1
  vec: native
  n_timesteps: 105000
  n_envs: 8
  eval_freq: 15000
  eval_episodes: 16
  eval_seed: 10000
  checkpoint_freq: 50000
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
    top_quantiles_to_drop_per_net: 2
    policy_kwargs: dict(log_std_init=-1.0, net_arch=[256, 256], n_quantiles=25, n_critics=2)
    residual: lqr_nominal
    residual_scale: 0.5
  versions:
    trailer_gym: 0.1.0
    stable_baselines3: 2.9.2
    torch: 2.13.0+cpu
    gymnasium: 1.4.0
    python: 3.11.7
