env_id: trailer_gym/SuitcaseSpeedRealistic-v0
controller: careful_until_rocked_tuned
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: careful_until_rocked_tuned
kind: baseline
knows: as careful_until_rocked, with its pace and calm threshold tuned on training
  seeds 0-31 of the id's nominal case (search_careful_until_rocked; domain randomisation
  off)
env_kwargs: {}
label: careful_until_rocked_tuned (1.3 m/s, calm 2 rad/s)
