env_id: trailer_gym/SuitcaseSpeed-v0
controller: sac_residual_dead_reckoning
run_seed: 4
episodes: 100
first_seed: 20000
last_seed: 20099
spec: sac_residual_dead_reckoning=runs/sweeps/suit_sac_res_dr_100k/runs/sac_SuitcaseSpeed-v0_s4
kind: agent
knows: 'the observation + what its base dead_reckoning knows (observation omega_x,
  v + memory + the scenario''s farthest bump: careful_then_fast with the distance
  integrated from the observed speed instead of an odometer): a residual policy'
env_kwargs: {}
label: sac_residual_dead_reckoning
model: runs/sweeps/suit_sac_res_dr_100k/runs/sac_SuitcaseSpeed-v0_s4
trained_config:
  env_id: trailer_gym/SuitcaseSpeed-v0
  algo: sac
  seed: 4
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
    policy_kwargs: dict(log_std_init=-1.0, net_arch=[256, 256])
    env_kwargs: dict(termination_penalty=1000.0)
    residual: dead_reckoning
    residual_scale: 0.5
  versions:
    trailer_gym: 0.1.0
    stable_baselines3: 2.9.2
    torch: 2.13.0+cpu
    gymnasium: 1.4.0
    python: 3.11.7
validation_score: 455.6
validation_score_source: 'agents/trained/SuitcaseSpeed-v0/selection.md at 6b4d716,
  to 4 significant digits: the run folder was not kept'
