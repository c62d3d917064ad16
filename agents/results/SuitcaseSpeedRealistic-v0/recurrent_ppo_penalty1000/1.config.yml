env_id: trailer_gym/SuitcaseSpeedRealistic-v0
controller: recurrent_ppo_penalty1000
run_seed: 1
episodes: 100
first_seed: 20000
last_seed: 20099
spec: recurrent_ppo_penalty1000=runs/sweeps/recurrent_ppo_penalty1000_SuitcaseSpeedRealistic-v0_seeds0-2/runs/recurrent_ppo_SuitcaseSpeedRealistic-v0_s1
kind: agent
knows: the observation (a trained policy)
env_kwargs: {}
label: recurrent_ppo_penalty1000
model: runs/sweeps/recurrent_ppo_penalty1000_SuitcaseSpeedRealistic-v0_seeds0-2/runs/recurrent_ppo_SuitcaseSpeedRealistic-v0_s1
trained_config:
  env_id: trailer_gym/SuitcaseSpeedRealistic-v0
  algo: recurrent_ppo
  seed: 1
  vec: native
  n_timesteps: 100000
  n_envs: 8
  eval_freq: 12500
  eval_episodes: 64
  eval_seed: 10000
  checkpoint_freq: 1000000
  resume: null
  hyperparams:
    n_envs: 8
    n_timesteps: 100000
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
    env_kwargs: dict(termination_penalty=1000.0)
  versions:
    trailer_gym: 0.1.0
    stable_baselines3: 2.9.2
    torch: 2.13.0+cpu
    gymnasium: 1.4.0
    python: 3.11.7
