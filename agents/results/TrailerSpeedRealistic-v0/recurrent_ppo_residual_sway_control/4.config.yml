env_id: trailer_gym/TrailerSpeedRealistic-v0
controller: recurrent_ppo_residual_sway_control
run_seed: 4
episodes: 100
first_seed: 20000
last_seed: 20099
spec: recurrent_ppo_residual_sway_control=runs/sweeps/recurrent_ppo_residual_sway_control_TrailerSpeedRealistic-v0_seeds3-9/runs/recurrent_ppo_TrailerSpeedRealistic-v0_s4
kind: agent
knows: 'the observation + what its base sway_control knows (observation psi_d, v,
  v_des (full or sensors): yaw-rate envelope over 1.5 s, brakes at 4 m/s^2 once it
  exceeds 0.05 rad/s until below 0.04, then back to v_des (tuned on seeds 0-31)):
  a residual policy'
env_kwargs: {}
label: recurrent_ppo_residual_sway_control
model: runs/sweeps/recurrent_ppo_residual_sway_control_TrailerSpeedRealistic-v0_seeds3-9/runs/recurrent_ppo_TrailerSpeedRealistic-v0_s4
trained_config:
  env_id: trailer_gym/TrailerSpeedRealistic-v0
  algo: recurrent_ppo
  seed: 4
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
    gamma: 0.99
    gae_lambda: 0.95
    learning_rate: 0.0003
    clip_range: 0.2
    ent_coef: 0.0
    max_grad_norm: 0.5
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[64], vf=[64]), lstm_hidden_size=64,
      enable_critic_lstm=True)
    residual: sway_control
    residual_scale: 0.5
  versions:
    trailer_gym: 0.1.0
    stable_baselines3: 2.9.2
    torch: 2.13.0+cpu
    gymnasium: 1.4.0
    python: 3.11.7
