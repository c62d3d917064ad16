env_id: trailer_gym/TrailerSpeedRealistic-v0
controller: ppo_residual_sway_control_stack8_1m
run_seed: 1
episodes: 100
first_seed: 20000
last_seed: 20099
spec: ppo_residual_sway_control_stack8_1m=runs/sweeps/trlreal_ppo_res_sc_stack8_1m/runs/ppo_TrailerSpeedRealistic-v0_s1
kind: agent
knows: 'the observation + what its base sway_control knows (observation psi_d, v,
  v_des (full or sensors): yaw-rate envelope over 1.5 s, brakes at 4 m/s^2 once it
  exceeds 0.05 rad/s until below 0.04, then back to v_des (tuned on seeds 0-31)):
  a residual policy, seeing its latest 8 observations side by side (frame_stack)'
env_kwargs: {}
label: ppo_residual_sway_control_stack8_1m
model: runs/sweeps/trlreal_ppo_res_sc_stack8_1m/runs/ppo_TrailerSpeedRealistic-v0_s1
trained_config:
  env_id: trailer_gym/TrailerSpeedRealistic-v0
  algo: ppo
  seed: 1
  vec: native
  n_timesteps: 1000000
  n_envs: 8
  eval_freq: 50000
  eval_episodes: 16
  eval_seed: 10000
  checkpoint_freq: 50000
  resume: null
  hyperparams:
    n_envs: 8
    n_timesteps: 1000000
    policy: MlpPolicy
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
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))
    residual: sway_control
    residual_scale: 0.5
    frame_stack: 8
  versions:
    trailer_gym: 0.1.0
    stable_baselines3: 2.9.2
    torch: 2.13.0+cpu
    gymnasium: 1.4.0
    python: 3.11.7
validation_score: 414.5089416503906
