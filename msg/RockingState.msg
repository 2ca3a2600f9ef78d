# Predicted state of one monitored object on the deck (rock/slide model, SI units).
# header.stamp: time of the deck sample this state belongs to (the input's header stamp).
# header.frame_id: the deck frame (parameter frame_id; an input in another frame is reported).
std_msgs/Header header
string object_name

# Contact mode
uint8 MODE_REST=0
uint8 MODE_SLIDE=1
uint8 MODE_ROCK=2
uint8 MODE_ROCK_SLIDE=3
uint8 MODE_OVERTURNED=4
uint8 MODE_LIFTOFF=5
uint8 MODE_STALLED=6
uint8 mode

# Risk level at this sample (instantaneous; RiskAlert.level is the annunciated one)
uint8 RISK_REST=0
uint8 RISK_ROCKING=1
uint8 RISK_SLIDING=2
uint8 RISK_WARNING=3
uint8 RISK_CRITICAL=4
uint8 RISK_OVERTURNED=5
uint8 risk_level

# Model flags (bit field, accumulated since the object was last reset)
uint32 FLAG_LIFTOFF=1
uint32 FLAG_OVERTURNED=2
uint32 FLAG_SLIP_DIRECTION=4
uint32 FLAG_ZENO_SETTLED=8
uint32 FLAG_ENERGY_UNDEFINED=16
uint32 FLAG_IMPACT_FALLBACK=32
uint32 FLAG_LANDED_FLAT=64
uint32 FLAG_STALLED=128
uint32 FLAG_CORNER_ROCKING=256
uint32 flags

float64 theta               # rotation [rad]; > 0 pivots on the object's -x bottom corner
float64 theta_dot           # rotation rate [rad/s]
float64 theta_norm          # theta / psi [1]; |theta_norm| = 1 puts the centre of mass over the corner
float64 x                   # centre-of-mass horizontal displacement from the start [m]
float64 x_dot               # centre-of-mass horizontal velocity relative to the deck [m/s]
float64 net_slide           # base (sliding) displacement since the start [m]
float64 slip_velocity       # base slip velocity [m/s]
float64 energy_ratio        # rocking energy / energy to overturn, E / E_crit [1]; NaN if undefined
float64 max_theta_norm      # largest |theta_norm| since the start [1]
float64 max_energy_ratio    # largest energy_ratio since the start [1]
float64 max_abs_slide       # largest slide length since the start [m] (the vector's with a depth)
uint32 impact_count         # impacts since the start
uint32 significant_impact_count  # impacts with pre-impact |dTheta/dtau| >= 0.01

# The plane across the object's axis (its y axis; width = the object's footprint depth; the
# fields above are the plane along its axis). An object without a depth is planar: this plane
# is not modelled, mode_across is MODE_NOT_MODELLED and its floats are NaN.
uint8 PLANE_ALONG=0
uint8 PLANE_ACROSS=1
uint8 governing_plane       # the plane whose state sets risk_level (the along one on a tie)
uint8 MODE_NOT_MODELLED=255
uint8 mode_across           # contact mode across (MODE_*)
float64 theta_across        # rotation across [rad]; > 0 pivots on the object's -y bottom edge
float64 theta_dot_across    # [rad/s]
float64 theta_norm_across   # theta_across / psi_across [1], psi_across = atan(depth / height)
float64 net_slide_across    # base displacement along the object's y axis since the start [m]
float64 slip_velocity_across  # base slip velocity along the object's y axis [m/s]
float64 energy_ratio_across   # E / E_crit across [1]; NaN if undefined
float64 max_theta_norm_across  # largest |theta_norm_across| since the start [1]
