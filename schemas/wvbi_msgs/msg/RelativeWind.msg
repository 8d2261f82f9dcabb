# wvbi_msgs/msg/RelativeWind (wvbi log schema version 1)
# Wind relative to the moving vehicle. speed: magnitude of the relative wind velocity, m/s.
# yaw_angle: angle between the relative wind velocity and the vehicle's direction of travel, rad
# (0 for a pure head wind, pi/2 for a crosswind on a vehicle at rest; positive for wind coming
# from the windward, -y, side).
float64 speed
float64 yaw_angle
