env_id: trailer_gym/TrailerSpeedRealistic-v0
controller: brake
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: brake
kind: baseline
knows: 'observation psi_d, v: brakes fully to 6 m/s once |psi_d| > 0.05 rad/s, latched'
env_kwargs: {}
label: brake
