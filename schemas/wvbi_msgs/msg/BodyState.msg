# wvbi_msgs/msg/BodyState (wvbi log schema version 1)
# Motion of the vehicle's degrees of freedom. Entry i of each array is the degree of freedom named
# by entry i of the channel metadata `labels`; its units are entry i of `entry_units` (JSON arrays):
# m, m/s, m/s2 for translations and rad, rad/s, rad/s2 for rotations.
float64[] displacement
float64[] velocity
float64[] acceleration
