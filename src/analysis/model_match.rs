//! `wvbi identify --bridge`: the bridge model's modes at a record's sensors, and each
//! identified mode's partner among them by MAC.
//!
//! A sensor is a deck-surface point (x along the deck, offset across) and a direction. Its
//! model shape is the same row over the reduced DOFs that the simulator records the point's
//! acceleration with (`simulate::contact::DeckLine::points`: u_z + theta_x e vertically, u_y
//! laterally), applied to each mode's vector; the modes are the modal solver's
//! (`model::analyse_modes`, as `wvbi modes`). Positions come from the record: a wvbi log's
//! sensors channel (the bridge file's `[deck] sensors`) carries each one's x and offset; its
//! other channels carry x (its control points' offsets are the bridge file's `[deck]
//! control_points`, its sidewalk points' the `[deck] sidewalk_offset_m`); a channel map's deck
//! signals give `x_m` and `offset_m`. Each identified mode is paired with the model mode of the highest MAC
//! (ties: the lower mode); its damping is compared with the model's Rayleigh ratio at the
//! model frequency.

use crate::model::calibrate::{self, TargetMode};
use crate::model::{self, Bridge, ModalError, ModalParams, ModeKind, ModeRequest};
use crate::table::IdentifiedModeRow;
use faer::c64;

use crate::oma;
use crate::simulate::contact::DeckLine;

use super::map::{Axis, ChannelMap};

/// Where a channel's signal was measured, as the log says (positions across the deck are the
/// bridge file's or the map's: [`sensors`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelOrigin {
    /// The signal's location: `sidewalk`, a control point's name, a map's location.
    pub location: String,
    /// The direction.
    pub axis: Axis,
    /// The point's label in its channel (a sidewalk node's id, a control point's name).
    pub label: Option<String>,
    /// x along the deck, m, when the log gives it.
    pub x_m: Option<f64>,
    /// Offset across the deck, m, when the log gives it (the bridge file's `[deck] sensors`).
    pub offset_m: Option<f64>,
}

/// The bridge model's modes at a record's sensors and each identified mode's partner.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelComparison {
    /// The model's lowest modes at the sensors.
    pub modes: Vec<ModelMode>,
    /// Per identified mode, its partner among `modes`.
    pub partners: Vec<Option<ModelPartner>>,
}

/// A sensor on the deck: where it sits and what it measures.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    /// The channel name (as in the identified shapes).
    pub channel: String,
    /// Position along the deck, m.
    pub x_m: f64,
    /// Offset across the deck from its axis, m (+y).
    pub offset_m: f64,
    /// The direction measured (vertical or lateral).
    pub axis: Axis,
}

/// A model mode at the sensors.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelMode {
    /// Its number, 1 for the lowest frequency.
    pub mode: usize,
    pub frequency_hz: f64,
    pub kind: ModeKind,
    /// The bridge's Rayleigh damping ratio at its frequency.
    pub damping_ratio: f64,
    /// The shape at each sensor (in the sensors' order), largest entry 1.
    pub shape: Vec<f64>,
}

/// An identified mode's partner.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelPartner {
    /// Index into the model modes.
    pub index: usize,
    /// MAC of the identified (complex) shape with the model shape.
    pub mac: f64,
    /// The model shape scaled to the identified shape's real part (least squares).
    pub shape: Vec<f64>,
}

/// Why the model's modes could not be taken at the sensors.
#[derive(Debug, thiserror::Error)]
pub enum ModelMatchError {
    /// The bridge has no usable deck line.
    #[error("{bridge}: {message}")]
    Deck { bridge: String, message: String },
    /// A sensor off the deck.
    #[error(
        "sensor `{channel}`: x = {x_m} m lies off the deck of {bridge} (expected {from_m} to {to_m} m)"
    )]
    OffDeck {
        bridge: String,
        channel: String,
        x_m: f64,
        from_m: f64,
        to_m: f64,
    },
    /// A direction the deck rows do not model.
    #[error(
        "sensor `{channel}`: the {axis} direction is not modelled at deck points (expected vertical or lateral)"
    )]
    Axis { channel: String, axis: &'static str },
    /// A channel whose position is not known.
    #[error("{file}: {field}: sensor `{channel}` has no position: {expected}")]
    NoPosition {
        file: String,
        field: String,
        channel: String,
        expected: String,
    },
    /// An `identified_modes` table that cannot be a calibration's targets.
    #[error("{file}: record `{record}` mode {mode}: {message}")]
    Identified {
        file: String,
        record: String,
        mode: i64,
        message: String,
    },
    /// The modal solver failed.
    #[error("{bridge}: modal analysis")]
    Modal {
        bridge: String,
        #[source]
        source: ModalError,
    },
}

/// The sensors of an identified record (its path, channel names and their origins): each
/// channel's x from the log (or the map's `x_m`), its offset across from the log (a sensors
/// channel's `offset_m`), else from the bridge file (a control point's `offset_m`, the sidewalk
/// line's `sidewalk_offset_m`), or the map's `offset_m` (0, the deck axis, when left out).
pub fn sensors(
    (log_path, channels, origins): (&str, &[String], &[ChannelOrigin]),
    bridge: &Bridge,
    bridge_name: &str,
    map: Option<&ChannelMap>,
) -> Result<Vec<Sensor>, ModelMatchError> {
    let no_position =
        |file: &str, field: String, channel: &str, expected: &str| ModelMatchError::NoPosition {
            file: file.to_string(),
            field,
            channel: channel.to_string(),
            expected: expected.to_string(),
        };
    let deck = bridge.deck.as_ref();
    let mut out = Vec::with_capacity(channels.len());
    for (channel, origin) in channels.iter().zip(origins) {
        let (x_m, offset_m) = if let Some(map) = map {
            let file = map.path.display().to_string();
            let s = (map.signals.iter())
                .find(|s| s.location == origin.location && s.axis == origin.axis)
                .expect("the record's channels come from the map's signals");
            let x_m = s.x_m.ok_or_else(|| {
                let field = format!("signal[{}].x_m", s.index);
                no_position(&file, field, channel, "x_m, m along the deck")
            })?;
            (x_m, s.offset_m.unwrap_or(0.0))
        } else {
            let x_m = origin.x_m.ok_or_else(|| {
                let field = format!("channel `{}` metadata x_m", origin.location);
                no_position(log_path, field, channel, "x of every deck point")
            })?;
            let label = origin.label.as_deref().unwrap_or(&origin.location);
            let offset_m = if origin.offset_m.is_some() {
                origin.offset_m
            } else if origin.location == "sidewalk" {
                deck.and_then(|d| d.sidewalk_offset_m)
            } else {
                (deck.into_iter().flat_map(|d| &d.control_points))
                    .find(|c| c.name == label)
                    .map(|c| c.offset_m)
            };
            let field = if origin.location == "sidewalk" {
                "deck.sidewalk_offset_m".to_string()
            } else {
                format!("deck.control_points (name = \"{label}\")")
            };
            let offset_m = offset_m.ok_or_else(|| {
                no_position(
                    bridge_name,
                    field,
                    channel,
                    "the point's offset across the deck",
                )
            })?;
            (x_m, offset_m)
        };
        out.push(Sensor {
            channel: channel.clone(),
            x_m,
            offset_m,
            axis: origin.axis,
        });
    }
    Ok(out)
}

/// The lowest modes of a bridge, solved once, to be taken at any record's sensors
/// ([`BridgeModes::at`]).
pub struct BridgeModes<'a> {
    bridge: &'a Bridge,
    name: String,
    deck: DeckLine,
    fe: model::FeModel,
    modes: model::Modes,
    summary: Vec<model::ModeSummary>,
}

impl<'a> BridgeModes<'a> {
    /// The lowest `count` modes of `bridge` (named `bridge_name` in errors).
    pub fn solve(
        bridge: &'a Bridge,
        bridge_name: &str,
        count: usize,
    ) -> Result<BridgeModes<'a>, ModelMatchError> {
        let deck = DeckLine::new(bridge).map_err(|message| ModelMatchError::Deck {
            bridge: bridge_name.to_string(),
            message,
        })?;
        let request = ModeRequest::Count(count.min(bridge.nodes.len() * 6));
        let (fe, modes, summary) = model::analyse_modes(bridge, request, ModalParams::default())
            .map_err(|source| ModelMatchError::Modal {
                bridge: bridge_name.to_string(),
                source,
            })?;
        Ok(BridgeModes {
            bridge,
            name: bridge_name.to_string(),
            deck,
            fe,
            modes,
            summary,
        })
    }

    /// The modes at `sensors`.
    pub fn at(&self, sensors: &[Sensor]) -> Result<Vec<ModelMode>, ModelMatchError> {
        shapes_at(self, sensors)
    }
}

fn shapes_at(solved: &BridgeModes, sensors: &[Sensor]) -> Result<Vec<ModelMode>, ModelMatchError> {
    let BridgeModes {
        bridge,
        name: bridge_name,
        deck,
        fe,
        modes,
        summary,
    } = solved;
    let bridge: &Bridge = bridge;
    let (from_m, to_m) = deck.x_range_m();
    let mut rows = Vec::with_capacity(sensors.len());
    for s in sensors {
        let point = deck.points(bridge, fe, s.x_m, &[s.offset_m]);
        let Some(mut point) = point else {
            return Err(ModelMatchError::OffDeck {
                bridge: bridge_name.to_string(),
                channel: s.channel.clone(),
                x_m: s.x_m,
                from_m,
                to_m,
            });
        };
        let p = point.remove(0);
        rows.push(match s.axis {
            Axis::Vertical => p.vertical,
            Axis::Lateral => p.lateral,
            Axis::Longitudinal => {
                return Err(ModelMatchError::Axis {
                    channel: s.channel.clone(),
                    axis: s.axis.name(),
                });
            }
        });
    }
    let out = summary
        .iter()
        .enumerate()
        .map(|(j, m)| {
            let col = modes.shapes.col(j);
            let vector: Vec<f64> = (0..col.nrows()).map(|i| col[i]).collect();
            let mut shape: Vec<f64> = rows.iter().map(|r| model::field::dot(r, &vector)).collect();
            scale_to_largest(&mut shape);
            ModelMode {
                mode: j + 1,
                frequency_hz: m.frequency_hz,
                kind: m.kind,
                damping_ratio: bridge.damping.ratio_at(m.frequency_hz),
                shape,
            }
        })
        .collect();
    Ok(out)
}

/// Scales `shape` so that its largest entry (in magnitude) is 1 (a zero shape stays zero).
fn scale_to_largest(shape: &mut [f64]) {
    let largest = shape
        .iter()
        .fold(0.0, |a: f64, &v| if v.abs() > a.abs() { v } else { a });
    if largest != 0.0 {
        shape.iter_mut().for_each(|v| *v /= largest);
    }
}

/// The model mode of the highest MAC with `identified` (ties: the lower mode), or `None` when
/// there are no model modes.
pub fn best_partner(identified: &[c64], model_modes: &[ModelMode]) -> Option<ModelPartner> {
    let mut best: Option<(usize, f64)> = None;
    for (j, m) in model_modes.iter().enumerate() {
        let mac = oma::mac_real(identified, &m.shape);
        if best.is_none_or(|(_, b)| mac > b) {
            best = Some((j, mac));
        }
    }
    let (index, mac) = best?;
    let model = &model_modes[index].shape;
    let (cross, norm) = identified
        .iter()
        .zip(model)
        .fold((0.0, 0.0), |(c, n), (a, b)| (c + a.re * b, n + b * b));
    let scale = if norm > 0.0 { cross / norm } else { 0.0 };
    Some(ModelPartner {
        index,
        mac,
        shape: model.iter().map(|v| v * scale).collect(),
    })
}

/// The least MAC with its model mode at which an identified mode becomes a calibration target.
pub const MIN_TARGET_MAC: f64 = 0.9;

/// An `identified_modes` table as a calibration's targets.
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifiedTargets {
    /// One per identified mode kept, weighted by its uncertainty.
    pub targets: Vec<TargetMode>,
    /// Each target's model mode (index into the starting model's modes, ascending frequency).
    pub references: Vec<Option<usize>>,
    /// The modes left out, and why.
    pub skipped: Vec<String>,
}

/// The identified modes of `rows` (read from `file`, written by `wvbi identify --bridge` with
/// the bridge whose lowest modes' frequencies are `start_hz`) as targets: each mode at its
/// frequency, following its best-MAC model mode, of that mode's kind, weighted by its
/// frequency's spread (`calibrate::weights_from_spreads`). A mode whose MAC is below
/// [`MIN_TARGET_MAC`], or whose model mode another mode of the record matches better, is left
/// out. A table compared with another bridge (its model frequencies not `start_hz`) is an
/// error.
pub fn calibration_targets(
    rows: &[IdentifiedModeRow],
    file: &str,
    start_hz: &[f64],
) -> Result<IdentifiedTargets, ModelMatchError> {
    let mut modes: Vec<&IdentifiedModeRow> = Vec::new();
    for r in rows {
        if !modes
            .iter()
            .any(|m| m.record == r.record && m.mode == r.mode)
        {
            modes.push(r);
        }
    }
    let err = |r: &IdentifiedModeRow, message: String| ModelMatchError::Identified {
        file: file.to_string(),
        record: r.record.clone(),
        mode: r.mode,
        message,
    };
    let mut kept: Vec<(&IdentifiedModeRow, usize, f64)> = Vec::new();
    let mut skipped = Vec::new();
    for r in &modes {
        let (Some(model), Some(f_model), Some(mac)) =
            (r.model_mode, r.model_frequency_hz, r.model_mac)
        else {
            let message = "no model mode: identify with --bridge BRIDGE.toml first".to_string();
            return Err(err(r, message));
        };
        let index = (model - 1) as usize;
        let f_start = start_hz.get(index).copied().unwrap_or(f64::NAN);
        let same = (f_model / f_start - 1.0).abs() < 1e-6; // false for NaN too
        if !same {
            let message = format!(
                "compared with model mode {model} at {f_model} Hz, but this bridge's mode {model} is at {f_start} Hz: identify with --bridge naming this bridge file"
            );
            return Err(err(r, message));
        }
        let rival = (modes.iter()).find(|o| {
            o.record == r.record && o.model_mode == r.model_mode && o.model_mac > r.model_mac
        });
        if mac < MIN_TARGET_MAC {
            skipped.push(format!(
                "record `{}` mode {}: MAC {mac:.3} with model mode {model}, below {MIN_TARGET_MAC}",
                r.record, r.mode
            ));
        } else if let Some(o) = rival {
            skipped.push(format!(
                "record `{}` mode {}: model mode {model} matches mode {} better",
                r.record, r.mode, o.mode
            ));
        } else {
            kept.push((r, index, r.frequency_sd_hz / r.frequency_hz));
        }
    }
    let spreads: Vec<f64> = kept.iter().map(|k| k.2).collect();
    let weights = calibrate::weights_from_spreads(&spreads);
    let targets = (kept.iter().zip(weights))
        .map(|((r, _, _), weight)| TargetMode {
            frequency_hz: r.frequency_hz,
            kind: r
                .model_kind
                .as_deref()
                .and_then(ModeKind::parse)
                .unwrap_or(ModeKind::Mixed),
            location: Some(format!("{file}: record {} mode {}", r.record, r.mode)),
            weight,
        })
        .collect();
    Ok(IdentifiedTargets {
        targets,
        references: kept.iter().map(|k| Some(k.1)).collect(),
        skipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(shape: &[f64]) -> ModelMode {
        ModelMode {
            mode: 1,
            frequency_hz: 1.0,
            kind: ModeKind::Vertical,
            damping_ratio: 0.01,
            shape: shape.to_vec(),
        }
    }

    #[test]
    fn the_partner_is_the_highest_mac_scaled_to_the_identified_shape() {
        let modes = [mode(&[1.0, 1.0, 1.0]), mode(&[1.0, 0.0, -1.0])];
        let identified = [
            c64::new(-0.5, 0.01),
            c64::new(0.0, 0.0),
            c64::new(0.5, -0.01),
        ];
        let p = best_partner(&identified, &modes).unwrap();
        assert_eq!(p.index, 1);
        assert!((p.mac - 1.0).abs() < 1e-3, "{}", p.mac);
        // Least squares: s = (-0.5 - 0.5) / 2 = -0.5.
        assert_eq!(p.shape, vec![-0.5, 0.0, 0.5]);
        assert_eq!(best_partner(&identified, &[]), None);
    }

    fn row(mode: i64, model: i64, f_model_hz: f64, mac: f64) -> IdentifiedModeRow {
        IdentifiedModeRow {
            record: "r".into(),
            log_path: "r.mcap".into(),
            duration_s: 600.0,
            sample_rate_hz: 12.5,
            mode,
            frequency_hz: 1.0 + mode as f64,
            frequency_sd_hz: 0.0,
            damping_ratio: 0.01,
            damping_ratio_sd: 0.0,
            poles: 20,
            lowest_order: 4,
            mpc: 1.0,
            fdd_frequency_hz: None,
            fdd_mac: None,
            model_mode: Some(model),
            model_kind: Some("vertical".into()),
            model_frequency_hz: Some(f_model_hz),
            model_damping_ratio: Some(0.01),
            model_mac: Some(mac),
            channel: "C1 vertical".into(),
            shape: 1.0,
            shape_imag: 0.0,
            model_shape: Some(1.0),
        }
    }

    #[test]
    fn identified_modes_become_targets_following_their_model_modes() {
        let start_hz = [2.0, 3.0, 4.0];
        // Mode 1 -> model 1; mode 2 -> model 3 at a low MAC; modes 3 and 4 -> model 2, 4 better.
        let rows = [
            row(1, 1, 2.0, 0.99),
            row(1, 1, 2.0, 0.99),
            row(2, 3, 4.0, 0.6),
            row(3, 2, 3.0, 0.95),
            row(4, 2, 3.0, 0.97),
        ];
        let t = calibration_targets(&rows, "t.parquet", &start_hz).unwrap();
        assert_eq!(t.references, vec![Some(0), Some(1)]);
        let f: Vec<f64> = t.targets.iter().map(|t| t.frequency_hz).collect();
        assert_eq!(f, vec![2.0, 5.0]);
        assert_eq!(t.targets[1].kind, ModeKind::Vertical);
        assert_eq!(t.skipped.len(), 2, "{:?}", t.skipped);
        // Compared with another bridge: an error naming the mode.
        let e = calibration_targets(&rows[..1], "t.parquet", &[2.1]).unwrap_err();
        assert!(
            matches!(e, ModelMatchError::Identified { mode: 1, .. }),
            "{e}"
        );
        // Without --bridge: an error.
        let mut bare = row(1, 1, 2.0, 0.99);
        bare.model_mode = None;
        assert!(calibration_targets(&[bare], "t.parquet", &start_hz).is_err());
    }

    #[test]
    fn scaling_keeps_the_sign_of_the_largest_entry() {
        let mut s = [0.5, -2.0, 1.0];
        scale_to_largest(&mut s);
        assert_eq!(s, [-0.25, 1.0, -0.5]);
    }
}
