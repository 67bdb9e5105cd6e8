# Parameters of the adhesion_estimator node (ROS 2 params file).
#
#   ros2 run wheel_rail_adhesion adhesion_estimator --ros-args --params-file <this file>
#
# The rig keys describe the wheelset and contact of one rig; every recording carries its own
# copy in <recording>/rig.yaml (see the recording contract, bag-format.md). The values below
# are those of the bundled roller-rig recordings. The estimator keys tune the online
# estimator. Units are SI; "default" is the value used when the key is left out.
adhesion_estimator:
  ros__parameters:
    # --- rig (required; no defaults: they come from the rig's parameter sheet) ---
    wheel_radius: 0.46            # declared rolling radius R of the wheel [m]
    wheel_inertia: 220.0          # polar inertia J of the braked wheelset with discs [kg m^2]
    normal_load: 63765.0          # normal force Q per wheel-rail contact [N]
    contacts_per_axle: 2          # number n of wheel-rail contacts sharing the brake torque [-]
    contact_semi_axis_a: 0.0065   # Hertz contact semi-axis a in the rolling direction [m]
    contact_semi_axis_b: 0.0055   # Hertz contact semi-axis b in the lateral direction [m]
    axles: [wheelset_1]           # wheelset names, as in JointState name[] of the inputs [-]

    # --- axles of other nodes ---
    # wheelset names on the input topics that other estimator nodes own: their readings
    # are skipped, not refused (one node per group of axles, e.g. per bogie, each on a core
    # of its own); [none]: every name on the topics is one of ours [-] (default [none])
    other_axles: [none]

    # --- models ---
    # friction law f(w) inside Polach's creep-force model, by registry name; "auto" runs a
    # bank of laws and reports the most probable [-] (default "polach_exponential")
    friction_law: polach_exponential
    # Polach's k_S/k_A for the online filter; 1 = one reduction factor k (Polach 1999);
    # <= 0 estimates k_A and k_S separately (Polach 2005) [-] (default 0.0: estimated)
    slip_area_ratio: 0.0
    # shear modulus G of wheel and rail steel [Pa] (default 8.1e10)
    shear_modulus: 8.1e+10
    # Poisson's ratio nu of wheel and rail steel, selects Kalker's coefficients [-]
    # (default 0.25)
    poisson_ratio: 0.25

    # --- timing ---
    # rate of the adhesion measurements and estimates [Hz] (default 50.0)
    publish_rate: 50.0
    # below this vehicle speed V the creepage is ill-defined and no estimate is made [m/s]
    # (default 1.0)
    min_vehicle_speed: 1.0
    # an input older than this is stale: the estimate is flagged instead of updated [s]
    # (default 0.3)
    stale_timeout: 0.3
    # how long the input aligner waits for a late channel before holding its last value,
    # on the header.stamp clock [s] (default 0.15)
    alignment_delay: 0.15
    # window of the straight-line fit that gives the wheel acceleration domega/dt [s]
    # (default 0.04)
    derivative_window: 0.04
    # learn the rolling-radius error while the wheelset rolls freely and correct creepage
    # and adhesion with it (WSP wheel-diameter compensation, EN 15595) [-] (default true)
    radius_calibration: true
    # largest |R_true/R - 1| the radius calibration applies [-] (default 0.03)
    radius_calibration_bound: 0.03

    # --- noise (tuning; may be changed while the node runs) ---
    # standard deviation of the wheel angular speed omega noise [rad/s] (default 0.01)
    wheel_speed_noise: 0.01
    # standard deviation of the vehicle speed V noise [m/s] (default 0.003)
    vehicle_speed_noise: 0.003
    # standard deviation of the brake torque T_b noise [N m] (default 100.0)
    brake_torque_noise: 100.0
    # standard deviation of what the creep curve cannot represent [-, adhesion coefficient]
    # (default 0.004)
    model_noise: 0.004
    # random walk of the friction-law parameters (unbounded coordinates) [1/sqrt(s)]
    # (default 0.02)
    parameter_drift: 0.02
    # prior standard deviation of the unbounded friction-law parameters [-] (default 1.0)
    prior_spread: 1.0

    # --- robustness (tuning; may be changed while the node runs) ---
    # chi-square probability of the outlier gate: a measurement outside it is an outlier
    # [-] (default 0.999)
    gate_probability: 0.999
    # this many outliers in a row are taken as a new surface condition (e.g. dry to wet)
    # rather than outliers [-] (default 3)
    change_detection_count: 3

    # --- plausibility gate (each input sample, before alignment; a refused one is counted
    # and shown on /diagnostics, see estimation/plausibility.py) ---
    # fastest the rig runs: |V| above it, or omega*R above 1.5 times it, is refused [m/s]
    # (default 120.0)
    max_vehicle_speed: 120.0
    # largest |dV/dt| of the vehicle speed, braking or driving; a faster change is a
    # glitch [m/s^2] (default 10.0)
    max_vehicle_acceleration: 10.0
    # the brake actuator's range: lowest torque, negative in traction [N m] (default -1.0e5)
    min_brake_torque: -1.0e+5
    # ... and highest torque [N m] (default 1.0e5)
    max_brake_torque: 1.0e+5
    # fastest slew of the brake torque; a faster change (braking to traction between two
    # readings) is a glitch [N m/s] (default 1.0e6)
    max_brake_torque_rate: 1.0e+6
    # a stamp more than this ahead of the newest stamp is refused until several samples
    # from more than one channel confirm the jump [s] (default 1.0)
    max_stamp_lead: 1.0

    # --- effect the base model lacks (written by `wheel-rail-adhesion analyze` into
    # model.yaml; "none" and the defaults below leave the model as it is) ---
    # effect added to the model: none, thermal, cleaning, creepage_offset, sensor_delay or
    # speed_dependence [-] (default none)
    effect: none
    # effects added to the model, in the order analyze added them; [none]: none (the
    # online filter steps them all) [-] (default [none])
    effects: [none]
    # thermal: beta: friction loss per W [1/W] (default 1e-06)
    thermal_sensitivity: 1.0e-6
    # thermal: tau of contact heating [s] (default 1.0)
    thermal_time_constant: 1.0
    # thermal: theta_0: onset of the loss [W] (default 10000.0)
    thermal_onset_power: 1.0e+4
    # cleaning: gamma = f_clean/f_contaminated - 1 [-] (default 0.3)
    cleaning_gain: 0.3
    # cleaning: E_c: energy that removes 1/e [J] (default 100000.0)
    cleaning_energy: 1.0e+5
    # cleaning: tau_r of re-contamination [s] (default 10.0)
    recontamination_time: 10.0
    # creepage_offset: s_true - s_meas [-] (default 0.0)
    creepage_offset: 0.0
    # stamping delay of each channel: positive when its stamps lag the true time; only
    # the lags between channels are identifiable, analyze pins the vehicle speed's at 0
    # sensor_delay: lag of wheel speed [s] (default 0.0)
    wheel_speed_delay: 0.0
    # sensor_delay: lag of vehicle speed [s] (default 0.0)
    vehicle_speed_delay: 0.0
    # sensor_delay: lag of brake torque [s] (default 0.0)
    brake_torque_delay: 0.0
    # speed_dependence: c: dln(f)/dV [s/m] (default 0.0)
    friction_speed_coefficient: 0.0
    # speed_dependence: speed V_ref where the friction scale is 1 [m/s] (default 30.0)
    friction_reference_speed: 30.0
