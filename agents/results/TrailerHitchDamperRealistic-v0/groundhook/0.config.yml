env_id: trailer_gym/TrailerHitchDamperRealistic-v0
controller: groundhook
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: groundhook
kind: baseline
knows: 'observation u_d, psi_d + nominal l: continuous groundhook on the axle'
env_kwargs: {}
label: groundhook
