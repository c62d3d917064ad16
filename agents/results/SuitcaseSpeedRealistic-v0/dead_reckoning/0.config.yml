env_id: trailer_gym/SuitcaseSpeedRealistic-v0
controller: dead_reckoning
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: dead_reckoning
kind: baseline
knows: 'observation omega_x, v + memory + the scenario''s farthest bump: careful_then_fast
  with the distance integrated from the observed speed instead of an odometer'
env_kwargs: {}
label: dead_reckoning
