env_id: trailer_gym/TrailerHitchDamperRealistic-v0
controller: skyhook
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: skyhook
kind: baseline
knows: 'observation u_d, psi_d, phi_d + nominal geometry (l - e, f): continuous skyhook
  on the centre of mass'
env_kwargs: {}
label: skyhook
