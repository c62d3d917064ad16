env_id: trailer_gym/TrailerSpeedRealistic-v0
controller: sway_control
run_seed: 0
episodes: 100
first_seed: 20000
last_seed: 20099
spec: sway_control
kind: baseline
knows: 'observation psi_d, v, v_des (full or sensors): yaw-rate envelope over 1.5
  s, brakes at 4 m/s^2 once it exceeds 0.05 rad/s until below 0.04, then back to v_des
  (tuned on seeds 0-31)'
env_kwargs: {}
label: sway_control
