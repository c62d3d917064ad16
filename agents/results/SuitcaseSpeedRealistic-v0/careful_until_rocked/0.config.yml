env_id: trailer_gym/SuitcaseSpeedRealistic-v0
controller: careful_until_rocked
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: careful_until_rocked
kind: baseline
knows: 'observation omega_x, v + memory + the scenario''s farthest bump: dead_reckoning
  that also takes the bump as behind once |omega_x| has exceeded 0.05 rad/s'
env_kwargs: {}
label: careful_until_rocked
