# wvbi_msgs/msg/VehiclePosition (wvbi log schema version 1)
# Position of the vehicle's reference point along the deck: x from the west abutment, m.
float64 x
