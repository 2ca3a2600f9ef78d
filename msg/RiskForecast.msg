# Ensemble forecast for one monitored object: how likely it is to overturn, slide to its
# clearance or reach WARNING within the next `horizon` seconds if the sea stays as it was
# over the last `window` seconds. Published every forecast_period; see docs/model.md.
# header.stamp: the deck sample the forecast starts from (the objects' state there).
std_msgs/Header header
string object_name

float64 horizon             # [s] how far ahead
uint32 members              # deck futures drawn
float64 window              # [s] of deck input the deck model was fitted to
uint32 model_order          # order of the deck model (vector autoregression)

# Probabilities [1] at the sea level the window shows (a fit of the members' outcomes on
# the levels they were drawn at; docs/model.md) with their 95 % Monte Carlo intervals.
float64 p_overturn          # overturns within the horizon
float64 p_overturn_low
float64 p_overturn_high
float64 p_clearance         # |net slide| reaches the object's clearance
float64 p_clearance_low
float64 p_clearance_high
float64 p_warning           # risk level WARNING or above at some sample
float64 p_warning_low
float64 p_warning_high

float64 theta_norm_max_median   # largest |theta/psi| over the horizon [1]: median of members
float64 theta_norm_max_p95      # ... and its 95th percentile
float64 slide_max_median        # largest |net slide| over the horizon [m]: median
float64 slide_max_p95           # [m] 95th percentile
float64 time_to_overturn_mean   # [s] after header.stamp, among members that overturn; NaN if none

uint32 VALIDITY_WINDOW_SHORT=1    # less than forecast_window of contiguous input
uint32 VALIDITY_INPUT_GAPS=2      # a gap in the input inside the window
uint32 VALIDITY_NONSTATIONARY=4   # the window's halves differ in variance by > 2.5 times
uint32 VALIDITY_UNSTABLE_FIT=8    # no stable deck model fits the window
uint32 VALIDITY_HIGH_FREQUENCY=16 # strong input motion faster than the forecast resolves
uint32 VALIDITY_STALLED=32        # the solver stalled in some members
uint32 VALIDITY_LIFTOFF=64        # lift-off in some members (outside the model)
uint32 VALIDITY_LINE_SPECTRUM=128 # the input is a spectral line (a tone), not a sea
bool valid                  # none of the validity bits but STALLED and LIFTOFF
uint32 validity
string validity_reason      # the set bits in words ('' when valid)

uint8 level                 # forecast level (RiskAlert LEVEL_*): CRITICAL when p_overturn >=
                            # forecast_critical_probability, WARNING when p_overturn or
                            # p_clearance >= forecast_alert_probability, else REST (0)

# 95 % intervals of the same probabilities that also hold what the window cannot tell about
# the sea's level (the members are drawn at levels from its estimate's sampling law, and a
# fit of their outcomes on the level spans its 2.5-97.5 % range; docs/model.md). The
# p_*_low/high above are the members' Monte Carlo error alone. Readers of recordings made
# before these fields give NaN.
float64 p_overturn_sea_low
float64 p_overturn_sea_high
float64 p_clearance_sea_low
float64 p_clearance_sea_high
float64 p_warning_sea_low
float64 p_warning_sea_high

# [s] the width of the bins the deck model was fitted to: per forecast, the coarsest of
# forecast_dt_min x (1, 2, 5, ...) up to forecast_dt that holds all but 2 % of the input's
# variance (docs/model.md). NaN in recordings made before it.
float64 bin_width
