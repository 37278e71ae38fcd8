# A long swell arrives and eases while the pile hangs over port in head seas; then, back
# in the wind sea, paying out wire brings the counter-swing onto it.
# fc-monitor simulate bags/swell_on_pendulum.yaml
name: swell on the pendulum
description: >-
  Boom over port (slew 90 deg), 12.837 m of wire, the barge head to sea (waves from
  0 deg).  A 5 s wind sea (Hs 0.3 m): OK.  From 40 s a swell of Tp 26.5 s (Hs 2.5 m)
  on the longitudinal load pendulum (26.3 s): ERROR on the load tilt about y.  From
  120 s the swell eases to Hs 1.8 m: the tilt falls below the ERROR threshold minus the
  deadband, and after the 60 s off-delay the alert clears to WARN.  From 200 s the wind
  sea again: OK 60 s later.  From 270 s to 300 s the crane pays out wire to 25 m, which
  brings the wire-load counter-swing (3.9 s at 12.837 m, 6 s at 25 m) onto the wind
  sea: WARN, then ERROR on the hook swing (x) to the end.
duration_s: 360
start_time_utc: '2024-06-01T08:00:00Z'
joint_state_rate_hz: 10
spectrum_period_s: 10
slew_noise_deg: 0.02
wire_noise_m: 0.002
seed: 1
slew_deg: [[0, 90], [360, 90]]
wire_length_m: [[0, 12.837], [270, 12.837], [300, 25.0], [360, 25.0]]
seas:
  - {start_s: 0, hs_m: 0.3, tp_s: 5.0, gamma: 3.3, heading_deg: 0}
  - {start_s: 40, hs_m: 2.5, tp_s: 26.5, gamma: 3.3, heading_deg: 0}
  - {start_s: 120, hs_m: 1.8, tp_s: 26.5, gamma: 3.3, heading_deg: 0}
  - {start_s: 200, hs_m: 0.3, tp_s: 5.0, gamma: 3.3, heading_deg: 0}
