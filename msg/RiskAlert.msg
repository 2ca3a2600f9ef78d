# Overturning / sliding risk of one monitored object. Published when its level changes and
# at a low steady rate (latched: transient-local durability, depth 1 per publisher).
# header.stamp: time of the deck sample at which the level was assessed.
std_msgs/Header header
string object_name

uint8 LEVEL_REST=0
uint8 LEVEL_ROCKING=1
uint8 LEVEL_SLIDING=2
uint8 LEVEL_WARNING=3
uint8 LEVEL_CRITICAL=4
uint8 LEVEL_OVERTURNED=5
uint8 level                 # annunciated: with deadband and on/off delays (alert_* parameters)
uint8 previous_level
bool changed                # true when this message reports a change of level

string reason               # human-readable: which measure crossed which threshold
float64 energy_ratio        # E / E_crit [1] of the plane that sets the level; NaN if undefined
float64 theta_norm          # theta / psi [1] of that plane
float64 net_slide           # the slide's length [m] (the slide vector's with a depth)
float64 clearance           # the object's sliding clearance [m]
