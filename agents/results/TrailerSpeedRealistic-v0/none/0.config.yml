env_id: trailer_gym/TrailerSpeedRealistic-v0
controller: none
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: none
kind: baseline
knows: 'nothing: holds the speed (damper: c1 = c1_min)'
env_kwargs: {}
label: none
