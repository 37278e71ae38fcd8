# The crane's joint states stop for 15 s: the alert goes STALE and recovers.
name: joint-state dropout
description: >-
  A 5 s wind sea (Hs 1.5 m) that no mode answers; boom over the stern (slew
  180 deg), hoisting from 12.837 m to 10 m of wire between 20 s and 40 s.  The
  crane's joint states stop from 50 s to 65 s (a sensor or network dropout).
duration_s: 100
start_time_utc: '2024-06-01T10:00:00Z'
joint_state_rate_hz: 10
spectrum_period_s: 10
slew_noise_deg: 0.02
wire_noise_m: 0.002
seed: 3
slew_deg: [[0, 180], [100, 180]]
wire_length_m: [[0, 12.837], [20, 12.837], [40, 10.0], [100, 10.0]]
seas:
  - {start_s: 0, hs_m: 1.5, tp_s: 5.0, gamma: 3.3}
joint_state_gaps: [[50, 65]]
