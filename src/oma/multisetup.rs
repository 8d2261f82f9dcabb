//! Multi-setup records merged by PoSER (post-separate estimation re-scaling; Brincker & Ventura,
//! Introduction to Operational Modal Analysis, 2015, section 11.4; Döhler & Mevel 2013 for the
//! alternatives). A long structure is measured in setups: the roving sensors move between
//! setups, the reference sensors stay put. Each setup is identified on its own
//! ([`super::identify`]); then its modes are paired with the first setup's and their shapes
//! glued into one shape over every sensor.
//!
//! - The references are the channels every setup holds (the caller checks that a name means one
//!   position in every setup); none is an error naming the setups.
//! - Pairing ([`PairingParams`]): a mode of the first setup and one of setup k are partners when
//!   their frequencies differ by at most `max_frequency_change` and the MAC of their shapes'
//!   reference entries is at least `min_reference_mac`; among candidates the smallest
//!   d = |df| / f + (1 - MAC_ref) first (the selection's cluster distance), each mode in one
//!   pair at most. A first-setup mode merges when it has a partner in every setup.
//! - Scaling: setup k's shape phi_k is brought to the first's on the references by least
//!   squares: s_k minimises |phi_ref_1 - s_k phi_ref_k|^2, s_k = (phi_ref_k^H phi_ref_1) /
//!   (phi_ref_k^H phi_ref_k) ([`poser_scale`]; the conjugate of (phi_ref_1^H phi_ref_k) /
//!   (phi_ref_k^H phi_ref_k), the same for real shapes); s_1 = 1.
//! - Merging: at each channel the mean of s_k phi_k over the setups that hold it (a roving
//!   channel's one setup, the references' every setup), then scaled so that its largest entry is
//!   1 ([`super::normalise_to_largest`]). Frequency and damping are the means over the setups,
//!   their spreads the sample standard deviations over the setups.

use faer::c64;

use super::{SelectedMode, mac, mpc, normalise_to_largest};

/// One setup's identification, as the merge reads it.
#[derive(Clone, Copy, Debug)]
pub struct SetupModes<'a> {
    /// The setup's name in errors (its log).
    pub name: &'a str,
    /// Its channels, in the order of the shapes' entries.
    pub channels: &'a [String],
    /// Its modes.
    pub modes: &'a [SelectedMode],
}

/// When a mode of a setup is the first setup's mode.
#[derive(Clone, Debug, PartialEq)]
pub struct PairingParams {
    /// The largest relative frequency difference (default 0.05).
    pub max_frequency_change: f64,
    /// The least MAC of the reference entries (default 0.9).
    pub min_reference_mac: f64,
}

impl Default for PairingParams {
    fn default() -> PairingParams {
        PairingParams {
            max_frequency_change: 0.05,
            min_reference_mac: 0.9,
        }
    }
}

/// A channel of the merged shape and the setups (indices) that measured it.
#[derive(Clone, Debug, PartialEq)]
pub struct MergedChannel {
    /// The channel's name.
    pub name: String,
    /// The setups that hold it, ascending (every setup for a reference).
    pub setups: Vec<usize>,
}

/// A setup's part of a merged mode.
#[derive(Clone, Debug, PartialEq)]
pub struct SetupPart {
    /// The mode's index among the setup's modes.
    pub mode: usize,
    /// The PoSER factor that brings the setup's shape to the first's on the references.
    pub scale: c64,
    /// MAC of the setup's reference entries with the first setup's (1 for the first).
    pub reference_mac: f64,
}

/// A mode over every setup's channels.
#[derive(Clone, Debug, PartialEq)]
pub struct MergedMode {
    /// The mean of the setups' frequencies, Hz.
    pub frequency_hz: f64,
    /// Their sample standard deviation, Hz.
    pub frequency_spread_hz: f64,
    /// The mean of the setups' damping ratios.
    pub damping_ratio: f64,
    /// Their sample standard deviation.
    pub damping_spread: f64,
    /// The merged shape at [`Merged::channels`], largest entry 1.
    pub shape: Vec<c64>,
    /// MPC of the merged shape.
    pub mpc: f64,
    /// The factor from the merge's scale (`shape` before its normalisation) to `shape`: a
    /// setup's shape times `part.scale * normalisation` sits on `shape`.
    pub normalisation: c64,
    /// Each setup's part, in the setups' order.
    pub parts: Vec<SetupPart>,
}

/// The merged record.
#[derive(Clone, Debug, PartialEq)]
pub struct Merged {
    /// Every channel: the first setup's in its order, then each later setup's new ones.
    pub channels: Vec<MergedChannel>,
    /// The reference channels (in every setup), in the first setup's order.
    pub references: Vec<String>,
    /// The modes paired in every setup, lowest frequency first.
    pub modes: Vec<MergedMode>,
}

/// Why setups could not be merged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MultiSetupError {
    /// Fewer than two setups.
    #[error("a multi-setup record needs at least two setups, got {}: {}", setups.len(), setups.join(", "))]
    TooFewSetups { setups: Vec<String> },
    /// No channel in every setup.
    #[error(
        "no reference sensor: no channel is in every setup (same name, position and direction) of {}",
        setups.join(", ")
    )]
    NoReference { setups: Vec<String> },
    /// A channel twice in one setup.
    #[error("setup {setup}: channel `{channel}` appears twice")]
    DuplicateChannel { setup: String, channel: String },
    /// A pairing setting out of range.
    #[error("invalid {name} = {value}: expected {expected}")]
    Parameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
}

/// The PoSER factor s minimising |reference - s other|^2 (0 when `other` is zero).
pub fn poser_scale(reference: &[c64], other: &[c64]) -> c64 {
    let mut cross = c64::new(0.0, 0.0);
    let mut norm = 0.0;
    for (r, o) in reference.iter().zip(other) {
        cross += o.conj() * r;
        norm += o.norm_sqr();
    }
    if norm == 0.0 {
        return c64::new(0.0, 0.0);
    }
    cross / norm
}

/// Merges the setups' modes (see the module doc).
pub fn merge_setups(
    setups: &[SetupModes],
    params: &PairingParams,
) -> Result<Merged, MultiSetupError> {
    check(setups, params)?;
    let channels = merged_channels(setups);
    let references: Vec<String> = (channels.iter())
        .filter(|c| c.setups.len() == setups.len())
        .map(|c| c.name.clone())
        .collect();
    if references.is_empty() {
        return Err(MultiSetupError::NoReference {
            setups: setups.iter().map(|s| s.name.to_string()).collect(),
        });
    }
    // Each setup's reference entries, in the references' order.
    let ref_shape = |s: &SetupModes, m: &SelectedMode| -> Vec<c64> {
        (references.iter())
            .map(|r| m.shape[index_of(s.channels, r)])
            .collect()
    };
    let first = &setups[0];
    let first_refs: Vec<Vec<c64>> = first.modes.iter().map(|m| ref_shape(first, m)).collect();
    // partners[k][j]: setup k's mode paired with the first setup's mode j.
    let partners: Vec<Vec<Option<(usize, f64)>>> = (setups.iter().skip(1))
        .map(|s| {
            let refs: Vec<Vec<c64>> = s.modes.iter().map(|m| ref_shape(s, m)).collect();
            pair(first.modes, &first_refs, s.modes, &refs, params)
        })
        .collect();
    let mut modes = Vec::new();
    for j in 0..first.modes.len() {
        let mut parts = vec![SetupPart {
            mode: j,
            scale: c64::new(1.0, 0.0),
            reference_mac: 1.0,
        }];
        for (k, p) in partners.iter().enumerate() {
            let Some((i, reference_mac)) = p[j] else {
                break;
            };
            let s = &setups[k + 1];
            let scale = poser_scale(&first_refs[j], &ref_shape(s, &s.modes[i]));
            parts.push(SetupPart {
                mode: i,
                scale,
                reference_mac,
            });
        }
        if parts.len() == setups.len() {
            modes.push(merge_mode(setups, &channels, parts));
        }
    }
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Ok(Merged {
        channels,
        references,
        modes,
    })
}

fn check(setups: &[SetupModes], params: &PairingParams) -> Result<(), MultiSetupError> {
    if setups.len() < 2 {
        return Err(MultiSetupError::TooFewSetups {
            setups: setups.iter().map(|s| s.name.to_string()).collect(),
        });
    }
    let df = params.max_frequency_change;
    if !(df.is_finite() && df > 0.0) {
        return Err(MultiSetupError::Parameter {
            name: "max_frequency_change",
            value: df,
            expected: "a positive fraction",
        });
    }
    let m = params.min_reference_mac;
    if !(0.0..=1.0).contains(&m) {
        return Err(MultiSetupError::Parameter {
            name: "min_reference_mac",
            value: m,
            expected: "a MAC between 0 and 1",
        });
    }
    for s in setups {
        for (i, c) in s.channels.iter().enumerate() {
            if s.channels[..i].contains(c) {
                return Err(MultiSetupError::DuplicateChannel {
                    setup: s.name.to_string(),
                    channel: c.clone(),
                });
            }
        }
    }
    Ok(())
}

/// The first setup's channels in its order, then each later setup's new ones, with the setups
/// that hold each.
fn merged_channels(setups: &[SetupModes]) -> Vec<MergedChannel> {
    let mut out: Vec<MergedChannel> = Vec::new();
    for (k, s) in setups.iter().enumerate() {
        for c in s.channels {
            match out.iter_mut().find(|m| &m.name == c) {
                Some(m) => m.setups.push(k),
                None => out.push(MergedChannel {
                    name: c.clone(),
                    setups: vec![k],
                }),
            }
        }
    }
    out
}

fn index_of(channels: &[String], name: &str) -> usize {
    (channels.iter())
        .position(|c| c == name)
        .expect("a merged channel is in the setups that hold it")
}

/// Pairs the first setup's modes with another's: every candidate pair within the bounds, the
/// smallest distance first, each mode once. Per first-setup mode, its partner and their
/// reference MAC.
fn pair(
    first: &[SelectedMode],
    first_refs: &[Vec<c64>],
    other: &[SelectedMode],
    other_refs: &[Vec<c64>],
    params: &PairingParams,
) -> Vec<Option<(usize, f64)>> {
    let mut candidates = Vec::new();
    for (j, a) in first.iter().enumerate() {
        for (i, b) in other.iter().enumerate() {
            let df = (b.frequency_hz - a.frequency_hz).abs() / a.frequency_hz;
            let m = mac(&first_refs[j], &other_refs[i]);
            if df <= params.max_frequency_change && m >= params.min_reference_mac {
                candidates.push((df + (1.0 - m), j, i, m));
            }
        }
    }
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut out = vec![None; first.len()];
    let mut taken = vec![false; other.len()];
    for (_, j, i, m) in candidates {
        if out[j].is_none() && !taken[i] {
            out[j] = Some((i, m));
            taken[i] = true;
        }
    }
    out
}

/// One mode from its setups' parts.
fn merge_mode(
    setups: &[SetupModes],
    channels: &[MergedChannel],
    parts: Vec<SetupPart>,
) -> MergedMode {
    let shape: Vec<c64> = (channels.iter())
        .map(|c| {
            let sum = c.setups.iter().fold(c64::new(0.0, 0.0), |acc, &k| {
                let s = &setups[k];
                let p = &parts[k];
                acc + p.scale * s.modes[p.mode].shape[index_of(s.channels, &c.name)]
            });
            sum / c.setups.len() as f64
        })
        .collect();
    // The largest entry (the first of equal ones), as `normalise_to_largest` picks it.
    let pivot = (shape.iter()).fold(
        c64::new(0.0, 0.0),
        |b, &v| if v.norm() > b.norm() { v } else { b },
    );
    let normalisation = if pivot.norm() > 0.0 {
        c64::new(1.0, 0.0) / pivot
    } else {
        c64::new(1.0, 0.0)
    };
    let normalised = normalise_to_largest(&shape);
    let of = |f: fn(&SelectedMode) -> f64| -> Vec<f64> {
        (parts.iter().zip(setups))
            .map(|(p, s)| f(&s.modes[p.mode]))
            .collect()
    };
    let (frequency_hz, frequency_spread_hz) = mean_sd(&of(|m| m.frequency_hz));
    let (damping_ratio, damping_spread) = mean_sd(&of(|m| m.damping_ratio));
    MergedMode {
        frequency_hz,
        frequency_spread_hz,
        damping_ratio,
        damping_spread,
        mpc: mpc(&normalised),
        shape: normalised,
        normalisation,
        parts,
    }
}

/// Mean and sample standard deviation (0 for one value).
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> c64 {
        c64::new(re, im)
    }

    /// A complex shape over eight channels `c0` .. `c7` (a sine with a small phase drift).
    fn exact(mode: usize) -> Vec<c64> {
        (0..8)
            .map(|i| {
                let x = (i as f64 + 0.5) / 8.0;
                let a = (std::f64::consts::PI * (mode + 1) as f64 * x).sin();
                c(a, 0.05 * a * x)
            })
            .collect()
    }

    fn mode(frequency_hz: f64, damping_ratio: f64, shape: Vec<c64>) -> SelectedMode {
        SelectedMode {
            frequency_hz,
            frequency_sd_hz: 0.0,
            damping_ratio,
            damping_ratio_sd: 0.0,
            mpc: mpc(&shape),
            shape: normalise_to_largest(&shape),
            poles: 10,
            lowest_order: 4,
        }
    }

    /// Setup `channels` of mode `m`'s exact shape times `scale`.
    fn part(m: usize, channels: &[usize], scale: c64) -> Vec<c64> {
        let phi = exact(m);
        channels.iter().map(|&i| phi[i] * scale).collect()
    }

    fn names(channels: &[usize]) -> Vec<String> {
        channels.iter().map(|i| format!("c{i}")).collect()
    }

    #[test]
    fn the_scale_is_the_least_squares_factor() {
        let r = [c(1.0, 0.5), c(-2.0, 0.25), c(0.5, -1.0)];
        let a = c(-0.7, 1.9);
        let other: Vec<c64> = r.iter().map(|v| v / a).collect();
        assert!((poser_scale(&r, &other) - a).norm() < 1e-14);
        // Real, not collinear: (1 * 1 + 0 * 1) / (1 + 1) = 0.5.
        let s = poser_scale(&[c(1.0, 0.0), c(0.0, 0.0)], &[c(1.0, 0.0), c(1.0, 0.0)]);
        assert!((s - c(0.5, 0.0)).norm() < 1e-15);
        assert_eq!(poser_scale(&r, &[c(0.0, 0.0); 3]), c(0.0, 0.0));
    }

    /// Two exact modes split over three setups (references c0 and c4), each setup's shape scaled
    /// by its own complex factor and listed in its own order with a spurious mode: the merge
    /// gives back the exact shapes, the mean frequencies and their spreads.
    #[test]
    fn the_merge_recovers_a_split_shape_exactly() {
        let chans = [vec![0, 4, 1, 2], vec![3, 4, 0, 5], vec![6, 0, 7, 4]];
        let scales = [
            [c(0.7, -0.2), c(1.5, 0.0)],
            [c(-1.3, 0.4), c(0.0, -2.0)],
            [c(0.0, 2.1), c(-0.4, -0.3)],
        ];
        let f = [[1.0, 3.0], [1.01, 3.03], [0.99, 2.97]];
        let zeta = [[0.010, 0.02], [0.012, 0.02], [0.014, 0.02]];
        let modes: Vec<Vec<SelectedMode>> = (0..3)
            .map(|k| {
                let m = |j: usize| mode(f[k][j], zeta[k][j], part(j, &chans[k], scales[k][j]));
                let spurious = mode(2.0, 0.05, part(4, &chans[k], c(1.0, 0.0)));
                match k {
                    1 => vec![spurious, m(1), m(0)],
                    _ => vec![m(0), m(1), spurious],
                }
            })
            .collect();
        let channel_names: Vec<Vec<String>> = chans.iter().map(|c| names(c)).collect();
        let setups: Vec<SetupModes> = (0..3)
            .map(|k| SetupModes {
                name: ["a.mcap", "b.mcap", "c.mcap"][k],
                channels: &channel_names[k],
                modes: &modes[k],
            })
            .collect();
        let merged = merge_setups(&setups, &PairingParams::default()).unwrap();
        let order: Vec<&str> = merged.channels.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(order, ["c0", "c4", "c1", "c2", "c3", "c5", "c6", "c7"]);
        assert_eq!(merged.references, ["c0", "c4"]);
        assert_eq!(merged.channels[2].setups, [0]);
        assert_eq!(merged.channels[1].setups, [0, 1, 2]);
        // The spurious mode (2 Hz) pairs across setups too: its shape is one, its frequency too.
        assert_eq!(merged.modes.len(), 3);
        for (j, m) in [(0, &merged.modes[0]), (1, &merged.modes[2])] {
            let phi = exact(j);
            let want: Vec<c64> = (merged.channels.iter())
                .map(|ch| phi[ch.name[1..].parse::<usize>().unwrap()])
                .collect();
            let want = normalise_to_largest(&want);
            for (got, want) in m.shape.iter().zip(&want) {
                assert!((got - want).norm() < 1e-13, "mode {j}: {got} vs {want}");
            }
            assert!((mac(&m.shape, &want) - 1.0).abs() < 1e-13);
            // A setup's shape times its scale and the normalisation lands on the merged shape.
            let p = &m.parts[1];
            let s = &setups[1];
            let at = index_of(s.channels, "c3");
            let on = s.modes[p.mode].shape[at] * p.scale * m.normalisation;
            assert!((on - m.shape[4]).norm() < 1e-13);
            assert!(
                m.parts
                    .iter()
                    .all(|p| (p.reference_mac - 1.0).abs() < 1e-12)
            );
        }
        let m = &merged.modes[0];
        assert_eq!(
            m.parts.iter().map(|p| p.mode).collect::<Vec<_>>(),
            [0, 2, 0]
        );
        assert!((m.frequency_hz - 1.0).abs() < 1e-14);
        assert!((m.frequency_spread_hz - 0.01).abs() < 1e-14);
        assert!((m.damping_ratio - 0.012).abs() < 1e-15);
        assert!((m.damping_spread - 0.002).abs() < 1e-15);
        assert!((merged.modes[2].frequency_spread_hz - 0.03).abs() < 1e-13);
    }

    #[test]
    fn a_mode_missing_from_a_setup_is_not_merged() {
        let (a, b) = (names(&[0, 1, 2]), names(&[0, 1, 3]));
        let first = [mode(1.0, 0.01, part(0, &[0, 1, 2], c(1.0, 0.0)))];
        // At the same frequency but another shape on the references (mode 3: MAC far below 0.9
        // on c0, c1), and a mode of the right shape 10 % off.
        let second = [
            mode(1.0, 0.01, part(3, &[0, 1, 3], c(1.0, 0.0))),
            mode(1.1, 0.01, part(0, &[0, 1, 3], c(1.0, 0.0))),
        ];
        let setups = [
            SetupModes {
                name: "a",
                channels: &a,
                modes: &first,
            },
            SetupModes {
                name: "b",
                channels: &b,
                modes: &second,
            },
        ];
        let merged = merge_setups(&setups, &PairingParams::default()).unwrap();
        assert!(merged.modes.is_empty());
        assert_eq!(merged.channels.len(), 4);
    }

    #[test]
    fn bad_setups_are_errors_naming_them() {
        let (a, b) = (names(&[0, 1]), names(&[2, 3]));
        let m = [mode(1.0, 0.01, part(0, &[0, 1], c(1.0, 0.0)))];
        let one = [SetupModes {
            name: "a.mcap",
            channels: &a,
            modes: &m,
        }];
        let e = merge_setups(&one, &PairingParams::default()).unwrap_err();
        assert_eq!(
            e,
            MultiSetupError::TooFewSetups {
                setups: vec!["a.mcap".into()]
            }
        );
        assert!(
            e.to_string().contains("at least two setups, got 1: a.mcap"),
            "{e}"
        );
        let disjoint = [
            one[0],
            SetupModes {
                name: "b.mcap",
                channels: &b,
                modes: &m,
            },
        ];
        let e = merge_setups(&disjoint, &PairingParams::default()).unwrap_err();
        assert!(
            matches!(&e, MultiSetupError::NoReference { setups } if setups == &["a.mcap", "b.mcap"])
        );
        assert!(e.to_string().contains("a.mcap, b.mcap"), "{e}");
        let twice = names(&[0, 0]);
        let bad = [
            one[0],
            SetupModes {
                name: "b.mcap",
                channels: &twice,
                modes: &m,
            },
        ];
        let e = merge_setups(&bad, &PairingParams::default()).unwrap_err();
        assert!(
            matches!(&e, MultiSetupError::DuplicateChannel { setup, channel } if setup == "b.mcap" && channel == "c0")
        );
        let ok = [one[0], one[0]];
        let params = PairingParams {
            min_reference_mac: 1.5,
            ..PairingParams::default()
        };
        let e = merge_setups(&ok, &params).unwrap_err();
        assert!(matches!(
            e,
            MultiSetupError::Parameter {
                name: "min_reference_mac",
                ..
            }
        ));
    }
}
