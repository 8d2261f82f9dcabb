//! The channel map of the measured-log tests (`tests/measured_log.rs`), also the seed of the
//! map fuzzing (`tests/fuzz_readers.rs`): a seat IMU in g with its own time field, and a deck
//! channel at mid-span.

pub const MAP: &str = r#"
[[signal]]
topic = "/imu/seat"
field = "accel.z"
location = "seat"
kind = "seat"
axis = "vertical"
unit = "g"
time_field = "stamp"

[[signal]]
topic = "/deck/mid"
field = "values[1]"
location = "mid_span"
kind = "deck"
axis = "vertical"
unit = "m/s2"
x_m = 77.0
"#;
