//! A synthetic run log with every reserved channel and known signals: for tests, the
//! interoperability checks, the benchmark and `wvbi inspect` demonstrations.
//!
//! Signals (t in s, x in m, L the deck length):
//! - sidewalk point at x: vertical `a_v sin(pi x / L) sin(2 pi f_v t)`, lateral
//!   `a_l sin(pi x / L) sin(2 pi f_l t)`, with a_v = 0.5 m/s2, f_v = 2.5 Hz, a_l = 0.2 m/s2,
//!   f_l = 1.25 Hz;
//! - control points: the same formula at their x; displacements the acceleration over -(2 pi f)^2;
//! - seat: vertical `1.0 sin(2 pi 4 t)`, lateral `0.5 sin(2 pi 1 t)`, m/s2;
//! - everything else: smooth deterministic values of the right magnitude.

use std::f64::consts::PI;
use std::path::Path;

use super::LogError;
use super::registry::{ChannelSpec, Reserved};
use super::run::RunMetadata;
use super::writer::{RunLogWriter, WrittenLog};

/// Size of the example.
#[derive(Clone, Debug)]
pub struct ExampleLog {
    /// Duration, s.
    pub duration_s: f64,
    /// Log rate of every channel, Hz.
    pub rate_hz: f64,
    /// Number of sidewalk points.
    pub sidewalk_points: usize,
    /// Number of wind field points.
    pub wind_points: usize,
    /// Deck length, m.
    pub deck_length_m: f64,
    /// Whether to write the channels other than the sidewalk (a smaller log for benchmarks).
    pub all_channels: bool,
    /// Amplitude of deterministic white noise added to the sidewalk, m/s2 (0: exact sines).
    /// Simulated accelerations have full-mantissa values that zstd barely compresses; the noise
    /// makes the example's file size realistic for benchmarks.
    pub sidewalk_noise_mps2: f64,
    /// Amplitude of the tyre load transfer: the LTR of each axle is
    /// `ltr_amplitude sin(0.5 t)` (default 0.2).
    pub ltr_amplitude: f64,
}

/// A deterministic uniform value in [-1, 1) from two integers (splitmix64).
fn noise(a: u64, b: u64) -> f64 {
    let mut z = a.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ b.wrapping_add(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

impl Default for ExampleLog {
    fn default() -> Self {
        ExampleLog {
            duration_s: 4.0,
            rate_hz: 200.0,
            sidewalk_points: 11,
            wind_points: 5,
            deck_length_m: 154.0,
            all_channels: true,
            sidewalk_noise_mps2: 0.0,
            ltr_amplitude: 0.2,
        }
    }
}

/// Sidewalk vertical amplitude, m/s2.
pub const SIDEWALK_VERTICAL_MPS2: f64 = 0.5;
/// Sidewalk vertical frequency, Hz.
pub const SIDEWALK_VERTICAL_HZ: f64 = 2.5;
/// Sidewalk lateral amplitude, m/s2.
pub const SIDEWALK_LATERAL_MPS2: f64 = 0.2;
/// Sidewalk lateral frequency, Hz.
pub const SIDEWALK_LATERAL_HZ: f64 = 1.25;
/// Seat vertical amplitude (m/s2) and frequency (Hz).
pub const SEAT_VERTICAL: (f64, f64) = (1.0, 4.0);
/// Seat lateral amplitude (m/s2) and frequency (Hz).
pub const SEAT_LATERAL: (f64, f64) = (0.5, 1.0);

/// The control points of the example: name and x, m.
pub const CONTROL_POINTS: [(&str, f64); 3] =
    [("quarter", 0.25), ("mid", 0.5), ("three_quarter", 0.75)];

/// The wheels of the example.
pub const WHEELS: [&str; 4] = ["front_left", "front_right", "rear_left", "rear_right"];

/// The body DOFs of the example and their units.
pub const BODY_DOFS: [(&str, &str); 3] = [("bounce", "m"), ("roll", "rad"), ("pitch", "rad")];

impl ExampleLog {
    /// The sidewalk point positions, m.
    pub fn sidewalk_x_m(&self) -> Vec<f64> {
        let n = self.sidewalk_points;
        (0..n)
            .map(|i| self.deck_length_m * (i as f64 + 0.5) / n as f64)
            .collect()
    }

    /// The run metadata it is written with.
    pub fn run_metadata(&self) -> RunMetadata {
        RunMetadata {
            run_id: "example".into(),
            seed: 1,
            solver: "synthetic".into(),
            parameters: [
                ("basic_wind_speed_mps".to_string(), "20".to_string()),
                ("vehicle_speed_kmh".to_string(), "60".to_string()),
            ]
            .into(),
            log_epoch_ns: 0,
        }
    }

    /// The resolved configuration it is written with.
    pub fn config_toml(&self) -> String {
        format!(
            "# synthetic example log\nduration_s = {}\nrate_hz = {}\nsidewalk_points = {}\n",
            self.duration_s, self.rate_hz, self.sidewalk_points
        )
    }

    /// Number of time steps.
    pub fn steps(&self) -> usize {
        (self.duration_s * self.rate_hz).round() as usize
    }

    /// Writes the log.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<WrittenLog, LogError> {
        self.write_run(path, &self.run_metadata(), &self.config_toml())
    }

    /// Writes the log with another run's identity (pipeline tests: a synthetic log standing in
    /// for a planned run).
    pub fn write_run(
        &self,
        path: impl AsRef<Path>,
        meta: &RunMetadata,
        config_toml: &str,
    ) -> Result<WrittenLog, LogError> {
        let mut log = RunLogWriter::create(path, meta, config_toml)?;
        let rate = self.rate_hz;
        let x = self.sidewalk_x_m();
        let labels =
            |prefix: &str, n: usize| (0..n).map(|i| format!("{prefix}{i}")).collect::<Vec<_>>();
        let sidewalk = log.add_channel(
            ChannelSpec::reserved(Reserved::SidewalkAcceleration, rate, labels("s", x.len()))
                .with_x_m(x.clone()),
        )?;
        let l = self.deck_length_m;
        let control_x: Vec<f64> = CONTROL_POINTS.iter().map(|(_, f)| f * l).collect();
        let control_labels: Vec<String> =
            CONTROL_POINTS.iter().map(|(n, _)| n.to_string()).collect();
        let wind_x: Vec<f64> = (0..self.wind_points)
            .map(|i| l * i as f64 / (self.wind_points.max(2) - 1) as f64)
            .collect();
        let others = if self.all_channels {
            Some((
                log.add_channel(
                    ChannelSpec::reserved(
                        Reserved::ControlAcceleration,
                        rate,
                        control_labels.clone(),
                    )
                    .with_x_m(control_x.clone()),
                )?,
                log.add_channel(
                    ChannelSpec::reserved(Reserved::ControlDisplacement, rate, control_labels)
                        .with_x_m(control_x.clone()),
                )?,
                log.add_channel(ChannelSpec::reserved(
                    Reserved::SeatAcceleration,
                    rate,
                    vec![],
                ))?,
                log.add_channel(
                    ChannelSpec::reserved(
                        Reserved::BodyState,
                        rate,
                        BODY_DOFS.iter().map(|(n, _)| n.to_string()).collect(),
                    )
                    .with_entry_units(BODY_DOFS.iter().map(|(_, u)| u.to_string()).collect()),
                )?,
                log.add_channel(ChannelSpec::reserved(
                    Reserved::TyreForce,
                    rate,
                    WHEELS.iter().map(|w| w.to_string()).collect(),
                ))?,
                log.add_channel(ChannelSpec::reserved(
                    Reserved::VehiclePosition,
                    rate,
                    vec![],
                ))?,
                log.add_channel(ChannelSpec::reserved(Reserved::WindVehicle, rate, vec![]))?,
                [
                    Reserved::WindFieldU,
                    Reserved::WindFieldV,
                    Reserved::WindFieldW,
                ]
                .map(|r| {
                    log.add_channel(
                        ChannelSpec::reserved(r, rate, labels("w", wind_x.len())).with_positions_m(
                            wind_x.clone(),
                            vec![0.0; wind_x.len()],
                            vec![20.0; wind_x.len()],
                        ),
                    )
                }),
            ))
        } else {
            None
        };
        let mut values = Vec::new();
        let shape = |x: f64| (PI * x / l).sin();
        let wv = 2.0 * PI * SIDEWALK_VERTICAL_HZ;
        let wl = 2.0 * PI * SIDEWALK_LATERAL_HZ;
        for step in 0..self.steps() {
            let t = step as f64 / rate;
            let t_ns = super::step_time_ns(step as u64, rate);
            let (sv, sl) = ((wv * t).sin(), (wl * t).sin());
            values.clear();
            values.extend(x.iter().map(|&x| SIDEWALK_VERTICAL_MPS2 * shape(x) * sv));
            values.extend(x.iter().map(|&x| SIDEWALK_LATERAL_MPS2 * shape(x) * sl));
            if self.sidewalk_noise_mps2 != 0.0 {
                for (i, v) in values.iter_mut().enumerate() {
                    *v += self.sidewalk_noise_mps2 * noise(step as u64, i as u64);
                }
            }
            log.write(sidewalk, t_ns, &values)?;
            let Some((ca, cd, seat, body, tyre, pos, wind, field)) = &others else {
                continue;
            };
            values.clear();
            values.extend(
                control_x
                    .iter()
                    .map(|&x| SIDEWALK_VERTICAL_MPS2 * shape(x) * sv),
            );
            values.extend(
                control_x
                    .iter()
                    .map(|&x| SIDEWALK_LATERAL_MPS2 * shape(x) * sl),
            );
            log.write(*ca, t_ns, &values)?;
            values.clear();
            values.extend(
                control_x
                    .iter()
                    .map(|&x| -SIDEWALK_VERTICAL_MPS2 * shape(x) * sv / (wv * wv)),
            );
            values.extend(
                control_x
                    .iter()
                    .map(|&x| -SIDEWALK_LATERAL_MPS2 * shape(x) * sl / (wl * wl)),
            );
            log.write(*cd, t_ns, &values)?;
            log.write(
                *seat,
                t_ns,
                &[
                    SEAT_VERTICAL.0 * (2.0 * PI * SEAT_VERTICAL.1 * t).sin(),
                    SEAT_LATERAL.0 * (2.0 * PI * SEAT_LATERAL.1 * t).sin(),
                ],
            )?;
            let b = [
                0.01 * (7.0 * t).sin(),
                0.002 * (3.0 * t).sin(),
                0.001 * (5.0 * t).cos(),
            ];
            values.clear();
            values.extend_from_slice(&b);
            values.extend(b.iter().enumerate().map(|(i, v)| v * (i as f64 + 3.0)));
            values.extend(
                b.iter()
                    .enumerate()
                    .map(|(i, v)| -v * (i as f64 + 3.0).powi(2)),
            );
            log.write(*body, t_ns, &values)?;
            let transfer = self.ltr_amplitude * (0.5 * t).sin();
            values.clear();
            values.extend([
                40e3 * (1.0 + transfer),
                40e3 * (1.0 - transfer),
                60e3 * (1.0 + transfer),
                60e3 * (1.0 - transfer),
            ]);
            values.extend([2e3, 2e3, 3e3, 3e3].map(|f| f * (1.0 + 0.1 * (2.0 * t).sin())));
            log.write(*tyre, t_ns, &values)?;
            log.write(*pos, t_ns, &[60.0 / 3.6 * t])?;
            log.write(
                *wind,
                t_ns,
                &[25.0 + (1.3 * t).sin(), 0.9 + 0.05 * (0.7 * t).cos()],
            )?;
            for (k, id) in field.iter().enumerate() {
                let id = *id.as_ref().map_err(|e| LogError::BadChannel {
                    topic: "/wind/field".into(),
                    message: e.to_string(),
                })?;
                values.clear();
                values.extend(wind_x.iter().map(|&xw| {
                    let mean = if k == 0 { 20.0 } else { 0.0 };
                    mean + (1.0 + k as f64) * (0.9 * t + xw / 30.0).sin()
                }));
                log.write(id, t_ns, &values)?;
            }
        }
        log.finish()
    }
}
