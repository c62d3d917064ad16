env_id: trailer_gym/TrailerSpeedRealistic-v0
controller: ppo_stack8
run_seed: 1
episodes: 100
first_seed: 20000
last_seed: 20099
spec: ppo_stack8=runs/sweeps/trlreal_ppo_stack8_200k/runs/ppo_TrailerSpeedRealistic-v0_s1
kind: agent
knows: the observation (a trained policy), seeing its latest 8 observations side by
  side (frame_stack)
env_kwargs: {}
label: ppo_stack8
model: runs/sweeps/trlreal_ppo_stack8_200k/runs/ppo_TrailerSpeedRealistic-v0_s1
trained_config:
  env_id: trailer_gym/TrailerSpeedRealistic-v0
  algo: ppo
  seed: 1
  vec: native
  n_timesteps: 200000
  n_envs: 8
  eval_freq: 20000
  eval_episodes: 16
  eval_seed: 10000
  checkpoint_freq: 100000
  resume: null
  hyperparams:
    n_envs: 8
    n_timesteps: 200000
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
    frame_stack: 8
  versions:
    trailer_gym: 0.1.0
    stable_baselines3: 2.9.2
    torch: 2.13.0+cpu
    gymnasium: 1.4.0
    python: 3.11.7
