# A load 20 % heavier than configured, seen by the IMUs on the barge and the load:
# the drift of the load mass the wire-load counter-swing says (issue 24).
name: load heavier than configured
description: >-
  The crane holds its load over the stern (slew 180 deg, wire 12.837 m) in a 0.3 m, 8 s
  sea from 135 deg (a wave spectrum every 120 s); the load is 243.7 t where the
  configuration says 203.1 t (truth load_mass_kg), with wind gusts on it.  IMUs on the
  barge (at its CG) and the load, 2 Hz.  The node's default windows of 20 min, worked
  out each minute: at 1200 s the first window says the load mass is 1.2 x configured;
  at 2400 s the second window that does not overlap the first says it again, and the
  alert's sentence ends with the drift's clause ("measured load mass 1.2 x configured
  (from the wire-load counter-swing periods): check the load and the barge's loading").
duration_s: 2520
start_time_utc: '2024-06-01T10:00:00Z'
joint_state_rate_hz: 1
spectrum_period_s: 120
slew_noise_deg: 0.02
wire_noise_m: 0.002
seed: 24
slew_deg: [[0, 180], [2520, 180]]
wire_length_m: [[0, 12.837], [2520, 12.837]]
seas:
  - {start_s: 0, hs_m: 0.3, tp_s: 8.0, gamma: 3.3, heading_deg: 135}
truth: {load_mass_kg: 243720, load_gust_force_n: 20000}
imu: {rate_hz: 2, load: true}
