env_id: trailer_gym/TrailerHitchDamperRealistic-v0
controller: on_off
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: on_off
kind: baseline
knows: 'observation u, u_d: c1_max while u u_d > 0'
env_kwargs: {}
label: on_off
