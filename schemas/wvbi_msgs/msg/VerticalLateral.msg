# wvbi_msgs/msg/VerticalLateral (wvbi log schema version 1)
# Vertical and lateral components at every labelled entry of a channel: sidewalk points, control
# points, wheels. Entry i of each array belongs to entry i of the channel metadata `labels` (and
# `x_m` where the channel has positions). The unit is the channel metadata `unit`.
# vertical: +z up; lateral: +y horizontal across the deck, positive leeward.
float64[] vertical
float64[] lateral
