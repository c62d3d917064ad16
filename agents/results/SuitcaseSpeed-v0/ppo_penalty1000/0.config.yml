env_id: trailer_gym/SuitcaseSpeed-v0
controller: ppo_penalty1000
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: ppo_penalty1000=runs/sweeps/ppo_pen1000_SuitcaseSpeed-v0/runs/ppo_SuitcaseSpeed-v0_s0
kind: agent
knows: the observation (a trained policy)
env_kwargs: {}
label: ppo_penalty1000
model: runs/sweeps/ppo_pen1000_SuitcaseSpeed-v0/runs/ppo_SuitcaseSpeed-v0_s0
trained_config:
  env_id: trailer_gym/SuitcaseSpeed-v0
  algo: ppo
  seed: 0
  vec: native
  n_timesteps: 100000
  n_envs: 8
  eval_freq: 20000
  eval_episodes: 32
  eval_seed: 10000
  checkpoint_freq: 100000
  resume: null
  hyperparams:
    n_envs: 8
    n_timesteps: 100000
    policy: MlpPolicy
    normalize: '{''norm_obs'': True, ''norm_reward'': True}'
    n_steps: 128
    batch_size: 256
    n_epochs: 10
    gamma: 0.99
    gae_lambda: 0.95
    learning_rate: 0.0003
    clip_range: 0.2
    ent_coef: 0.0
    policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))
    env_kwargs:
      termination_penalty: 1000.0
  versions:
    trailer_gym: 0.1.0
    stable_baselines3: 2.9.2
    torch: 2.13.0+cpu
    gymnasium: 1.4.0
    python: 3.11.7
