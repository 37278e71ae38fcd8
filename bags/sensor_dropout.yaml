# The crane's joint states stop for 15 s: the alert goes STALE and recovers.
name: joint-state dropout
description: >-
  Boom over the stern (slew 180 deg), head seas (waves from 0 deg), a 5 s wind sea
  (Hs 0.45 m) on the wire-load counter-swing (3.9 s at 12.837 m of wire): ERROR on the
  hook swing (x).  Hoisting from 12.837 m to 8 m of wire between 20 s and 40 s moves the
  counter-swing (3.2 s at 9 m) off the sea; on the way the hook swing rises and falls
  again (the barge's head-sea excitation has a hollow wherever its length is a whole
  number of wave lengths), so the alert clears, returns to ERROR over a hump at 10.3 m
  and clears again.  The crane's joint states stop from 50 s to 65 s (a sensor or
  network dropout): STALE, then clearing again; OK 60 s after the joint states return.
duration_s: 140
start_time_utc: '2024-06-01T10:00:00Z'
joint_state_rate_hz: 10
spectrum_period_s: 10
slew_noise_deg: 0.02
wire_noise_m: 0.002
seed: 3
slew_deg: [[0, 180], [140, 180]]
wire_length_m: [[0, 12.837], [20, 12.837], [40, 8.0], [140, 8.0]]
seas:
  - {start_s: 0, hs_m: 0.45, tp_s: 5.0, gamma: 3.3, heading_deg: 0}
joint_state_gaps: [[50, 65]]
