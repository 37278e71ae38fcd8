# A long swell arrives while the pile hangs over port; paying out wire moves the
# slow pendulum modes away from it.  fc-monitor simulate bags/swell_on_pendulum.yaml
name: swell on the pendulum
description: >-
  Boom over port (slew 90 deg) with 12.837 m of wire.  A 5 s wind sea (Hs 1.5 m),
  then from 60 s a swell of Tp 26.5 s (Hs 2 m) on the load pendulum modes (26.3 and
  27.5 s); from 150 s to 180 s the crane pays out wire to 25 m (pendulum near 43 s);
  from 240 s the wind sea again, now near the wire-load counter-swing (5.9 s at 25 m).
duration_s: 360
start_time_utc: '2024-06-01T08:00:00Z'
joint_state_rate_hz: 10
spectrum_period_s: 10
slew_noise_deg: 0.02
wire_noise_m: 0.002
seed: 1
slew_deg: [[0, 90], [360, 90]]
wire_length_m: [[0, 12.837], [150, 12.837], [180, 25.0], [360, 25.0]]
seas:
  - {start_s: 0, hs_m: 1.5, tp_s: 5.0, gamma: 3.3}
  - {start_s: 60, hs_m: 2.0, tp_s: 26.5, gamma: 3.3}
  - {start_s: 240, hs_m: 1.5, tp_s: 5.0, gamma: 3.3}
