env_id: trailer_gym/SuitcaseSpeedRealistic-v0
controller: careful_then_fast
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: careful_then_fast
kind: baseline
knows: 'observation distance (observe_distance=True), omega_x, v + the scenario''s
  farthest bump (obstacle_distance): at most 1.1 m/s until past it and |omega_x| <
  0.3 rad/s, then top speed (tuned on seeds 0-31)'
env_kwargs:
  observe_distance: true
label: careful_then_fast
