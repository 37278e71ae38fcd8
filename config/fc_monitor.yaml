# Parameters of the fc_monitor node:
#   ros2 run fc_monitor monitor --ros-args --params-file config/fc_monitor.yaml
# docs/ros.md and docs/assessment.md say what each value means.
fc_monitor:
  ros__parameters:
    model_file: ''                 # empty: config/omae2011_consistent.yaml (the paper's: omae2011_barge.yaml)
    formulation: ''                # '': the model file's; or paper, symmetric, consistent
    slew_joint: slew               # JointState joint of the slew, rad (0 = bow, +90 deg = port)
    hoist_joint: hoist             # JointState joint of the hoist, m of wire; '' for none
    slew_deadband_deg: 0.5         # smaller slew changes do not recompute the modes
    wire_deadband_m: 0.05          # smaller wire changes do not recompute the modes
    decision_period_s: 0.1         # a configuration change is decided at most this often, s
    sea_decision_period_s: 0.5     # a new sea at most this often, s (the newest each time)
    diagnostics_period_s: 1.0      # /diagnostics and the staleness check
    joint_state_expected_hz: 0.0   # the crane's joint-state rate; below half of it WARNs; 0: off
    log_dir: ''                    # empty: $ROS_HOME/fc_monitor (one sub-folder per run)
    log_enabled: true              # write the decision log
    log_max_file_mb: 256           # a log file is closed and the next one started past this
    log_max_total_mb: 4096         # the run's log in all; past it the oldest file is deleted
    log_sync_period_s: 1.0         # fsync the decision log at least this often; 0: never
    log_queue_size: 1000           # messages waiting for the log writer; more are dropped
    view_port: 0                   # the operator's view (docs/view.md): a TCP port; 0: off
    view_address: 127.0.0.1        # it listens here only: this machine (docs/deployment.md)
    barge_imu_x_m: 0.0             # barge IMU from the barge's CG: forward (docs/measured.md)
    barge_imu_y_m: 0.0             # ... to port
    barge_imu_z_m: 0.0             # ... up
    barge_imu_yaw_deg: 0.0         # the barge IMU's x axis from the bow, counter-clockwise
    load_imu_yaw_deg: 0.0          # the load IMU's x axis from the barge's x axis
    measured_window_s: 1200.0      # the window of measured motions of an identification
    measured_update_period_s: 60.0 # a full window is worked out again this often
    drift_tolerance: 0.05          # identified period off the model's by this: a WARN
    load_mass_tolerance: 0.1       # the load mass the counter-swing says off by this: a WARN
    imu_max_age_s: 2.0             # a silent barge IMU makes fc_monitor: measured STALE
    roll_damping_source: assumed   # measured: the identified roll damping replaces it
    roll_damping_max_std: 0.02     # ... once its standard deviation is below this
    joint_state_max_age_s: 2.0     # older joint states make the alert STALE
    spectrum_max_age_s: 300.0      # an older wave spectrum makes the alert STALE
    min_hs_m: 0.25                 # below this Hs nothing alarms
    hs_deadband_m: 0.05
    warn_amplification: 2.5        # effective spectral amplification that warns
    error_amplification: 5.0
    amplification_deadband: 0.25
    warn_band_energy: 0.1          # share of the wave energy near a mode that warns
    error_band_energy: 0.25
    band_energy_deadband: 0.02
    off_delay_s: 60.0              # metrics must stay low this long before the level falls
    # The predicted response (a model file with wave excitation; docs/ros.md):
    # wave_heading_deg: 0.0        # a fixed wave heading, deg (waves from, relative to the bow,
                                   # counter-clockwise); unset (NaN): none, the worst heading
    warn_utilisation: 0.7          # predicted most probable maximum / limit that warns
    error_utilisation: 1.0         # ... that is an error
    utilisation_deadband: 0.05     # utilisation must fall this far below a threshold
    duration_s: 10800.0            # operation duration of the most probable maximum, s (3 h)
    roll_damping_ratio: 0.05       # barge viscous roll damping, fraction of critical
                                   # (take it from a roll-decay test; docs/response.md)
    # The operation's limits (docs/response.md): a lift plan (limits, duration_s), and the
    # node's limits over the plan's (nested as limits: {tip_x: 1.5}, or limits.tip_x: 1.5);
    # unset (NaN): the plan's, else the default shown
    plan_file: ''                  # lift plan (YAML); empty: none
    # the weather window of wave_forecast (docs/planning.md): the bow's compass heading,
    # deg clockwise from north (unset, NaN: the worst heading at every forecast time)
    # barge_heading_deg: .nan
    forecast_max_age_s: 43200.0    # a forecast whose first time is older: window STALE, s
    # limits.barge_heave: .nan   # no limit by default
    # limits.barge_roll: .nan   # no limit by default
    # limits.barge_pitch: .nan   # no limit by default
    # limits.tip_x: 0.9807
    # limits.tip_y: 0.9807
    # limits.tip_z: 0.9807
    # limits.hook_x: 1
    # limits.hook_y: 1
    # limits.load_tilt_x: 2
    # limits.load_tilt_y: 2
    # limits.wire_tension: 0.9   # a fraction of the static tension
    # limits.wire_offlead_deg: 6
    # limits.wire_sidelead_deg: 4
