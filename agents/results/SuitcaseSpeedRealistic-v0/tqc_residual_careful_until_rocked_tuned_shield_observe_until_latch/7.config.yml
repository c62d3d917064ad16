env_id: trailer_gym/SuitcaseSpeedRealistic-v0
controller: tqc_residual_careful_until_rocked_tuned_shield_observe_until_latch
run_seed: 7
episodes: 100
first_seed: 20000
last_seed: 20099
spec: tqc_residual_careful_until_rocked_tuned_shield_observe_until_latch=runs/sweeps/suitreal_tqc_res_tuned_obs_latch_100k/runs/tqc_SuitcaseSpeedRealistic-v0_s7
kind: agent
knows: 'the observation + what its base careful_until_rocked_tuned knows (as careful_until_rocked,
  with its pace and calm threshold tuned on training seeds 0-31 of the id''s nominal
  case (search_careful_until_rocked; domain randomisation off)): a residual policy,
  seeing its base''s action and memory (residual_observe), never braking less than
  its base (residual_shield), correcting it only until it latches (residual_until_latch)'
env_kwargs: {}
label: tqc_residual_careful_until_rocked_tuned_shield_observe_until_latch
model: runs/sweeps/suitreal_tqc_res_tuned_obs_latch_100k/runs/tqc_SuitcaseSpeedRealistic-v0_s7
trained_config:
  env_id: trailer_gym/SuitcaseSpeedRealistic-v0
  algo: tqc
  seed: 7
  vec: native
  n_timesteps: 100000
  n_envs: 8
  eval_freq: 12500
  eval_episodes: 64
  eval_seed: 10000
  checkpoint_freq: 50000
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
    top_quantiles_to_drop_per_net: 2
    policy_kwargs: dict(log_std_init=-1.0, net_arch=[256, 256], n_quantiles=25, n_critics=2)
    env_kwargs: dict(termination_penalty=1000.0)
    residual: careful_until_rocked_tuned
    residual_scale: 0.5
    residual_shield: true
    residual_observe: true
    residual_until_latch: true
  versions:
    trailer_gym: 0.1.0
    stable_baselines3: 2.9.2
    torch: 2.13.0+cpu
    gymnasium: 1.4.0
    python: 3.11.7
validation_score: 465.9130859375
