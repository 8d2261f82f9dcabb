# wvbi_msgs/msg/VerticalLateralPoint (wvbi log schema version 1)
# Vertical and lateral components at one point (the driver's seat). The unit is the channel
# metadata `unit`. vertical: +z up; lateral: +y horizontal across the deck, positive leeward.
float64 vertical
float64 lateral
