//! The 11-DOF truck (paper, "The vehicle"): file format, matrices, contact and wind loads.
//! Filled in by the following commits.
