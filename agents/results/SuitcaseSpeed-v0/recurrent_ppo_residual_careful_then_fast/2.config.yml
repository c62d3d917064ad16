env_id: trailer_gym/SuitcaseSpeed-v0
controller: recurrent_ppo_residual_careful_then_fast
run_seed: 2
episodes: 100
first_seed: 20000
last_seed: 20099
spec: recurrent_ppo_residual_careful_then_fast=runs/sweeps/suit_rppo_odo_res_ctf/runs/recurrent_ppo_SuitcaseSpeed-v0_s2
kind: agent
knows: 'the observation + what its base careful_then_fast knows (observation distance
  (observe_distance=True), omega_x, v + the scenario''s farthest bump (obstacle_distance):
  at most 1.1 m/s until past it and |omega_x| < 0.3 rad/s, then top speed (tuned on
  seeds 0-31)): a residual policy'
env_kwargs:
  observe_distance: true
label: recurrent_ppo_residual_careful_then_fast
model: runs/sweeps/suit_rppo_odo_res_ctf/runs/recurrent_ppo_SuitcaseSpeed-v0_s2
trained_config:
  env_id: trailer_gym/SuitcaseSpeed-v0
  algo: recurrent_ppo
  seed: 2
  vec: native
  n_timesteps: 200000
  n_envs: 8
  eval_freq: 12500
  eval_episodes: 64
  eval_seed: 10000
  checkpoint_freq: 50000
  resume: null
  hyperparams:
    n_envs: 8
    n_timesteps: 200000
    policy: MlpLstmPolicy
    normalize: '{''norm_obs'': True, ''norm_reward'': True}'
    n_steps: 128
    batch_size: 256
    n_epochs: 10
    gamma: 0.99
    gae_lambda: 0.95
    learning_rate: 0.0003
    clip_range: 0.2
    ent_coef: 0.0
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[64], vf=[64]), lstm_hidden_size=64,
      enable_critic_lstm=True)
    env_kwargs: dict(termination_penalty=1000.0, observe_distance=True)
    residual: careful_then_fast
    residual_scale: 0.5
  versions:
    trailer_gym: 0.1.0
    stable_baselines3: 2.9.2
    torch: 2.13.0+cpu
    gymnasium: 1.4.0
    python: 3.11.7
