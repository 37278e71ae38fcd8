# A 9.5 s sea on the barge's roll while the crane slews: slewing does not move the
# barge modes, so the alarm stays.
name: roll sea during a slew
description: >-
  A 9.5 s sea (Hs 1.5 m) from the start, on the barge roll mode (9.5 s).  The boom
  stays over port bow (slew 60 deg) for 20 s, slews to over port quarter (120 deg)
  from 20 s to 80 s (1 deg/s), and stays there; wire 12.837 m.
duration_s: 120
start_time_utc: '2024-06-01T09:00:00Z'
joint_state_rate_hz: 10
spectrum_period_s: 20
slew_noise_deg: 0.02
wire_noise_m: 0.002
seed: 2
slew_deg: [[0, 60], [20, 60], [80, 120], [120, 120]]
wire_length_m: [[0, 12.837], [120, 12.837]]
seas:
  - {start_s: 0, hs_m: 1.5, tp_s: 9.5, gamma: 3.3}
