# The predicted states of every monitored object at one deck sample, in the order of the
# `objects` parameter. Published on ~/state_array at every accepted sample (never decimated),
# so one subscription sees each input's outcome for all objects.
# header.stamp: time of the deck sample (the input's header stamp).
# header.frame_id: the deck frame (parameter frame_id; as in each element).
std_msgs/Header header
RockingState[] states
