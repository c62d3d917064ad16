env_id: trailer_gym/TrailerHitchDamperRealistic-v0
controller: best_constant
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: best_constant
kind: baseline
knows: 'the nominal vehicle: one c1 tuned on training seeds 0-31 (protocol.TUNING_SEEDS),
  domain randomisation off'
env_kwargs: {}
label: best_constant (2000)
