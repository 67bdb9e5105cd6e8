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
# the data contradict the model (the innovations fail the NIS test, or the rails transmitted
# more than the model's limit): adhesion_limit_std is widened.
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
# creepage_offset: free-rolling creepage of the wheel on the declared radius [-], e/(1+e) for
# a rolling-radius error e = R_true/R - 1 learnt online (0 until learnt). creepage and
# optimal_creepage are on the declared radius (as a controller measures them), adhesion and
# adhesion_limit on the calibrated one.
float64 creepage_offset
string[] effects             # effects modelled (names of wheel_rail_adhesion.physics.effects); empty: plain model
string[] calibration_names   # further calibrated parameters in use, by parameter name
float64[] calibration_values # their values, each in its parameter's SI unit (same order as the names)
