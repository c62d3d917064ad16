env_id: trailer_gym/SuitcaseSpeedRealistic-v0
controller: careful
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: careful
kind: baseline
knows: 'observation v: walks at 0.6 m/s throughout'
env_kwargs: {}
label: careful
