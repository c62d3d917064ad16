env_id: trailer_gym/SuitcaseSpeedRealistic-v0
controller: slow
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: slow
kind: baseline
knows: 'observation omega_x, v: slows to 0.6 m/s once |omega_x| > 1 rad/s, latched'
env_kwargs: {}
label: slow
