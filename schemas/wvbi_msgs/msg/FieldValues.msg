# wvbi_msgs/msg/FieldValues (wvbi log schema version 1)
# One value per labelled entry (wind field points). Entry i belongs to entry i of the channel
# metadata `labels` (and `x_m`, `y_m`, `z_m` where the channel has positions). The unit is the
# channel metadata `unit`.
float64[] values
