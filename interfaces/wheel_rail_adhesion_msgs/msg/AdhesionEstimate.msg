# One axle's adhesion estimate, published by the adhesion_estimator node on
# adhesion_estimate and written by the replay into its output bag (topic /adhesion_estimate).
#
# Every quantity is in SI units; creepage and adhesion coefficients are dimensionless [-].
# The creepage is s = (omega r - V) / V (wheel circumferential speed omega r against the
# vehicle speed V), the adhesion coefficient mu = F_t / N (tangential over normal force).

# status: how far the limit can be trusted.
uint8 STATUS_OK = 0
# |s| has not yet reached half of optimal_creepage: adhesion_limit is an extrapolation.
uint8 STATUS_NOT_EXCITED = 1
# adhesion_limit_std above 10 % of adhesion_limit.
uint8 STATUS_LOW_CONFIDENCE = 2
# the measurements do not fit any friction law of the bank (model mismatch).
uint8 STATUS_MODEL_MISMATCH = 3

# header.stamp: sensor time of the measurement the estimate was made from (the input
# messages' header.stamp, not the time of publishing); header.frame_id: the axle, as in
# the adhesion_limit Vector3Stamped.
std_msgs/Header header
# axle name, as in the inputs' JointState name[] (same as header.frame_id).
string axle

# measurement
float64 vehicle_speed        # V [m/s]
float64 creepage             # measured creepage s [-]
float64 adhesion             # measured adhesion coefficient mu [-]

# adhesion limit at the current speed
float64 adhesion_limit       # predicted peak adhesion coefficient mu_max [-]
float64 adhesion_limit_std   # standard deviation of mu_max [-]
float64 optimal_creepage     # creepage s_opt at mu_max [-]
float64 optimal_creepage_std # standard deviation of s_opt [-]

# friction law (model bank)
string friction_law          # name of the most probable friction law
float64 law_probability      # its posterior probability [-], 0..1

uint8 status                 # one of the STATUS_* constants above

# true on the estimate that ended a run of outliers meaning a new surface (e.g. water on
# the rail): the filters re-opened their covariance and learn the new curve.
bool surface_change

# effects and calibrations in use
float64 creepage_offset      # creepage offset subtracted from the measured creepage [-] (radius calibration; 0: none)
string[] effects             # names of the effects modelled (wheel_rail_adhesion.physics.effects), empty: plain model
string[] calibration_names   # calibrated parameters in use, by their parameter name
float64[] calibration_values # their values, in the SI unit of each parameter (same order)
