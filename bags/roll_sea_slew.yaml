# A beam sea on the barge's roll while the crane slews: slewing does not move the roll
# mode, so the alarm stays; turning the barge head to sea clears it.
name: roll sea during a slew
description: >-
  Waves from port (beam seas, 90 deg), Tp 9.9 s on the barge roll mode (9.9 s): Hs 0.1 m,
  OK.  From 20 s the sea builds to Hs 0.3 m: ERROR on the load tilt about x, from the
  barge roll.  The boom slews from over port bow (slew 60 deg) to over port quarter
  (120 deg) from 30 s to 90 s (1 deg/s): slewing barely moves the roll mode, so ERROR
  stays.  At 100 s the barge has been turned head to sea (waves from 0 deg): the roll is
  no longer excited, and after the 60 s off-delay the alert clears to OK.  Wire 12.837 m.
duration_s: 180
start_time_utc: '2024-06-01T09:00:00Z'
joint_state_rate_hz: 10
spectrum_period_s: 20
slew_noise_deg: 0.02
wire_noise_m: 0.002
seed: 2
slew_deg: [[0, 60], [30, 60], [90, 120], [180, 120]]
wire_length_m: [[0, 12.837], [180, 12.837]]
seas:
  - {start_s: 0, hs_m: 0.1, tp_s: 9.9, gamma: 3.3, heading_deg: 90}
  - {start_s: 20, hs_m: 0.3, tp_s: 9.9, gamma: 3.3, heading_deg: 90}
  - {start_s: 100, hs_m: 0.3, tp_s: 9.9, gamma: 3.3, heading_deg: 0}
