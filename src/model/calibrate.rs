//! Modal updating: vary the numeric fields a bridge file declares in `[calibration]` (within their
//! bounds, ratios of each parameter's nominal value) so that the computed modes match target
//! frequencies. The outcome reports every parameter against its nominal value and flags those
//! that end at a bound (the data pull them past what the stated physics allows).
//!
//! Pairing: the k-th target of a kind is paired with the k-th mode of that kind of the starting
//! model (modes in ascending frequency); every trial model's modes are paired with those starting
//! modes by MAC (`pairing.rs`, one to one by descending MAC, at least 0.5), so a target follows its
//! mode's shape when the parameters reorder the modes (a left-out target's mode, in
//! `identifiability::leave_one_out`, is neither scored nor counted as spurious). Identified modes
//! (`wvbi calibrate --identified`) come already paired by MAC at the sensors with the starting
//! model's modes (`analysis::model_match`) and follow those ([`calibrate_following`]), weighted
//! by their uncertainty ([`weights_from_spreads`]). Objective: the sum of the weighted squared relative frequency errors of the pairs, plus
//! 1 for every target without a partner, plus, for every computed mode that is not paired but lies
//! below the highest target, its squared relative distance below 1.05 times that target (so that
//! modes of other kinds are pushed out of the band and the targets keep their order; not for
//! identified targets, whose unpaired model modes the caller leaves unscored: a record that
//! misses a weakly excited mode is no evidence of its absence). The
//! parameters move in log space, normalised to [0, 1] between their bounds, by a deterministic
//! Nelder-Mead search with restarts.
//!
//! The search edits the file's text (toml_edit, comments kept) and re-validates it at every
//! evaluation, so any numeric field, of the explicit or the parametric description, can be a
//! parameter. No IO: the caller reads and writes files.

use toml_edit::{DocumentMut, Value};

use super::bridge::Bridge;
use super::classify::{ModeKind, ModeSummary};
use super::input::RawBridge;
use super::modal::{ModalParams, ModeRequest};
use super::pairing::NodeTranslations;
use crate::config::{ConfigError, FieldPath, Segment, SourceFile};

/// A target mode.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetMode {
    pub frequency_hz: f64,
    pub kind: ModeKind,
    /// Where it was read, `file:line` (`None` for targets built in code).
    pub location: Option<String>,
    /// Its weight in the objective: 1 for a typed target; an identified mode's from its
    /// uncertainty ([`weights_from_spreads`]).
    pub weight: f64,
}

/// The least relative uncertainty of an identified frequency in the weights: the spread over
/// model orders underestimates it (oma.md section 6: between records the frequency of a
/// 300-2400 s record scatters by 0.06-0.2 %).
pub const MIN_RELATIVE_SD: f64 = 1e-3;

/// The weights of identified targets of relative uncertainties `relative_sd` (sd / f): 1 /
/// max(sd, [`MIN_RELATIVE_SD`])^2, normalised to a mean of 1 (so that an unpaired target costs
/// about what a typed one does).
pub fn weights_from_spreads(relative_sd: &[f64]) -> Vec<f64> {
    let raw: Vec<f64> = (relative_sd.iter())
        .map(|s| 1.0 / s.max(MIN_RELATIVE_SD).powi(2))
        .collect();
    let mean = raw.iter().sum::<f64>() / raw.len().max(1) as f64;
    raw.iter().map(|w| w / mean).collect()
}

/// Why calibration failed.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("{file}: {message}")]
    Targets { file: String, message: String },
    #[error("the bridge file declares no [calibration] parameters: nothing to vary")]
    NoParameters,
    #[error("calibration parameter `{path}`: {message}")]
    Parameter { path: String, message: String },
    #[error("modal analysis of the starting model failed")]
    Modal(#[from] super::modal::ModalError),
    /// A bound the site rules out: at that value the model breaks a `[site_facts]` fact.
    #[error(
        "{}: {field}: value {value} (`{path}` at this bound) breaks what is known of the site: {fact}: expected bounds inside the site's facts",
        file.display()
    )]
    SiteBound {
        file: std::path::PathBuf,
        /// `calibration.parameters[k].min_ratio` or `.max_ratio`.
        field: String,
        path: String,
        /// The parameter's value at that bound.
        value: f64,
        /// The fact and what the model gives there.
        fact: String,
    },
}

/// Search settings.
#[derive(Clone, Copy, Debug)]
pub struct CalibrationParams {
    /// Objective evaluations at most.
    pub max_evaluations: usize,
    /// Stop when the simplex's objective spread falls below this.
    pub tolerance: f64,
    /// Nelder-Mead restarts from the best point.
    pub restarts: usize,
}

impl Default for CalibrationParams {
    fn default() -> Self {
        CalibrationParams {
            max_evaluations: 1500,
            tolerance: 1e-12,
            restarts: 3,
        }
    }
}

/// One target and its partner.
#[derive(Clone, Debug)]
pub struct Pair {
    pub target: TargetMode,
    /// The computed mode paired with it, if any.
    pub computed: Option<ModeSummary>,
}

impl Pair {
    /// Relative frequency error, when paired.
    pub fn relative_error(&self) -> Option<f64> {
        self.computed
            .as_ref()
            .map(|c| (c.frequency_hz - self.target.frequency_hz) / self.target.frequency_hz)
    }
}

/// Which bound a parameter ended at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    Lower,
    Upper,
}

impl Bound {
    pub fn as_str(&self) -> &'static str {
        match self {
            Bound::Lower => "lower",
            Bound::Upper => "upper",
        }
    }
}

/// A calibrated parameter against its nominal value.
#[derive(Clone, Debug)]
pub struct ParameterOutcome {
    pub path: String,
    /// From the stated geometry and material.
    pub nominal: f64,
    /// The file's value before calibration.
    pub start: f64,
    pub calibrated: f64,
    pub min: f64,
    pub max: f64,
    /// The bound the calibrated value sits at (within 0.1 % of the log range), if any.
    pub at_bound: Option<Bound>,
}

impl ParameterOutcome {
    /// calibrated / nominal.
    pub fn ratio(&self) -> f64 {
        self.calibrated / self.nominal
    }
}

/// A value within this fraction of the log range of its bounds counts as at the bound.
const AT_BOUND_FRACTION: f64 = 1e-3;

fn at_bound(value: f64, min: f64, max: f64) -> Option<Bound> {
    let range = (max / min).ln();
    if (value / min).ln() <= AT_BOUND_FRACTION * range {
        Some(Bound::Lower)
    } else if (max / value).ln() <= AT_BOUND_FRACTION * range {
        Some(Bound::Upper)
    } else {
        None
    }
}

/// The outcome.
#[derive(Clone, Debug)]
pub struct Calibration {
    pub parameters: Vec<ParameterOutcome>,
    pub before: Vec<Pair>,
    pub after: Vec<Pair>,
    pub objective_before: f64,
    pub objective_after: f64,
    pub evaluations: usize,
    /// The bridge file with the calibrated values (comments kept).
    pub calibrated_text: String,
}

/// Parses a targets CSV: `#` comment lines, a header with `frequency_hz` and `kind` columns (and
/// optionally `mode`), one target per line.
pub fn parse_targets(name: &str, text: &str) -> Result<Vec<TargetMode>, CalibrationError> {
    let err = |line: usize, message: String| CalibrationError::Targets {
        file: format!("{name}:{line}"),
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (header_line, header) = lines.next().ok_or_else(|| {
        err(
            1,
            "no header line (expected `mode,frequency_hz,kind`)".into(),
        )
    })?;
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |c: &str| columns.iter().position(|x| *x == c);
    let (Some(fc), Some(kc)) = (col("frequency_hz"), col("kind")) else {
        return Err(err(
            header_line + 1,
            format!("header `{header}` must name the columns frequency_hz and kind"),
        ));
    };
    let mut targets = Vec::new();
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let f: f64 = cells
            .get(fc)
            .and_then(|c| c.parse().ok())
            .filter(|f: &f64| *f > 0.0 && f.is_finite())
            .ok_or_else(|| {
                err(
                    i + 1,
                    format!(
                        "frequency_hz `{}` must be a positive number",
                        cells.get(fc).unwrap_or(&"")
                    ),
                )
            })?;
        let kind_text = cells.get(kc).copied().unwrap_or("");
        let kind = ModeKind::parse(kind_text)
            .ok_or_else(|| err(i + 1, format!("kind `{kind_text}` is not one of lateral, vertical, torsional, longitudinal, mixed")))?;
        targets.push(TargetMode {
            frequency_hz: f,
            kind,
            location: Some(format!("{name}:{}", i + 1)),
            weight: 1.0,
        });
    }
    if targets.is_empty() {
        return Err(err(header_line + 1, "no targets after the header".into()));
    }
    Ok(targets)
}

/// Pairs targets with computed modes by kind and order.
pub fn pair(targets: &[TargetMode], computed: &[ModeSummary]) -> (Vec<Pair>, Vec<ModeSummary>) {
    let mut used = vec![false; computed.len()];
    let pairs = targets
        .iter()
        .map(|t| {
            let found = computed
                .iter()
                .enumerate()
                .position(|(i, c)| !used[i] && c.kind == t.kind);
            if let Some(i) = found {
                used[i] = true;
            }
            Pair {
                target: t.clone(),
                computed: found.map(|i| computed[i].clone()),
            }
        })
        .collect();
    let unpaired = computed
        .iter()
        .zip(&used)
        .filter(|(_, u)| !**u)
        .map(|(c, _)| c.clone())
        .collect();
    (pairs, unpaired)
}

/// A model's mode summaries with their node translations (for pairing by shape).
pub(super) struct Shaped {
    pub(super) summary: Vec<ModeSummary>,
    pub(super) shapes: NodeTranslations,
}

/// The lowest `count` modes of `bridge` with their shapes.
pub(super) fn shaped(bridge: &Bridge, count: usize) -> Result<Shaped, super::modal::ModalError> {
    let request = ModeRequest::Count(count.min(bridge.nodes.len() * 6));
    let (model, modes, summary) = super::analyse_modes(bridge, request, ModalParams::default())?;
    let shapes = NodeTranslations::new(bridge, &model, &modes);
    Ok(Shaped { summary, shapes })
}

/// The bridge file as an editable document (comments kept).
pub(super) fn parse_doc(source: &SourceFile) -> Result<DocumentMut, CalibrationError> {
    source.text.parse().map_err(|e: toml_edit::TomlError| {
        CalibrationError::Config(ConfigError::Field {
            path: source.path.clone(),
            location: None,
            field: String::new(),
            message: e.to_string(),
        })
    })
}

/// The least MAC at which a trial model's mode keeps a starting mode's target: low enough for
/// shapes that change as the parameters move, the pairing one to one by descending MAC.
const SHAPE_MIN_MAC: f64 = 0.5;

/// Each target's partner among `trial`'s modes: the mode paired (one to one, by descending
/// MAC) with the target's reference mode of the starting model (`references[k]`, an index into
/// `start.summary`); and the trial modes no target took, but for the partners of the starting
/// modes `unscored` (a target left out: neither scored nor a spurious mode).
fn pair_by_shape(
    targets: &[TargetMode],
    (references, unscored): (&[Option<usize>], &[usize]),
    trial: &Shaped,
    start: &Shaped,
) -> (Vec<Pair>, Vec<ModeSummary>) {
    let partners = trial.shapes.pair_with(&start.shapes, SHAPE_MIN_MAC);
    let mut used: Vec<bool> = (partners.iter())
        .map(|p| p.is_some_and(|(j, _)| unscored.contains(&j)))
        .collect();
    let pairs = (targets.iter().zip(references))
        .map(|(t, r)| {
            let i = r.and_then(|r| partners.iter().position(|p| p.is_some_and(|(j, _)| j == r)));
            if let Some(i) = i {
                used[i] = true;
            }
            Pair {
                target: t.clone(),
                computed: i.map(|i| trial.summary[i].clone()),
            }
        })
        .collect();
    let unpaired = (trial.summary.iter().zip(&used))
        .filter(|(_, u)| !**u)
        .map(|(c, _)| c.clone())
        .collect();
    (pairs, unpaired)
}

/// The starting model's partner of each target (kind and order): the shapes the calibration
/// follows.
pub fn references(targets: &[TargetMode], start: &[ModeSummary]) -> Vec<Option<usize>> {
    pair(targets, start)
        .0
        .iter()
        .map(|p| (p.computed.as_ref()).and_then(|c| start.iter().position(|m| m.index == c.index)))
        .collect()
}

fn objective(targets: &[TargetMode], (pairs, unpaired): (Vec<Pair>, Vec<ModeSummary>)) -> f64 {
    let top = targets.iter().map(|t| t.frequency_hz).fold(0.0, f64::max);
    let mut total: f64 = pairs
        .iter()
        .map(|p| p.target.weight * p.relative_error().map_or(1.0, |e| e * e))
        .sum();
    for c in unpaired {
        if c.frequency_hz < 1.05 * top {
            total += ((1.05 * top - c.frequency_hz) / top).powi(2);
        }
    }
    total
}

fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

/// The calibrated second moments whose section does not state its mass polar moment
/// (`mass_polar_moment_m4`): its rotary inertia is then rho (I_y + I_z), so tuning the stiffness
/// also moves the section's mass, which a stiffness parameter must not. One line per parameter.
pub fn moments_moving_mass(raw: &RawBridge) -> Vec<String> {
    let Some(calibration) = &raw.calibration else {
        return Vec::new();
    };
    calibration
        .parameters
        .iter()
        .filter_map(|p| {
            let path = FieldPath::parse(&p.path).ok()?;
            let [Segment::Key(table), Segment::Key(name), Segment::Key(field)] = path.segments()
            else {
                return None;
            };
            let moment = matches!(field.as_str(), "second_moment_y_m4" | "second_moment_z_m4");
            let section = raw.sections.get(name).filter(|_| table == "sections")?;
            (moment && section.mass_polar_moment_m4.is_none()).then(|| {
                format!(
                    "{} is calibrated but [sections.{name}] states no mass_polar_moment_m4: its \
                     rotary inertia rho (I_y + I_z) moves with the stiffness; state the geometry's",
                    p.path
                )
            })
        })
        .collect()
}

/// How many modes a calibration against `n` targets computes.
pub fn mode_count(n: usize) -> usize {
    (3 * n).max(n + 12)
}

/// Runs the calibration of `source` against `targets`. Each target is paired with the
/// starting model's mode of its kind and order, and every trial model's modes with those
/// starting modes by MAC (one to one, by descending MAC), so a mode keeps its target when the
/// parameters reorder the modes.
pub fn calibrate(
    source: &SourceFile,
    targets: &[TargetMode],
    params: CalibrationParams,
) -> Result<Calibration, CalibrationError> {
    let bridge = Bridge::from_source(source)?;
    let count = mode_count(targets.len());
    let start = shaped(&bridge, count)?;
    check_targets_have_partners(targets, &start.summary)?;
    let refs = references(targets, &start.summary);
    calibrate_following(source, targets, (&refs, &[]), count, params)
}

/// Every calibration parameter at each of its bounds (the others at the file's values) against
/// the file's `[site_facts]`: a bound at which the model breaks a fact is an error naming the
/// bound's field, its value and the fact (`site_facts`).
pub fn check_bounds_against_site(
    source: &SourceFile,
    bridge: &Bridge,
    doc: &DocumentMut,
    paths: &[FieldPath],
) -> Result<(), CalibrationError> {
    if !doc.contains_key("site_facts") {
        return Ok(());
    }
    for (k, (p, path)) in bridge.calibration.iter().zip(paths).enumerate() {
        for (bound, value) in [("min_ratio", p.min()), ("max_ratio", p.max())] {
            let mut trial = doc.clone();
            path.set(&mut trial, Value::from(value))
                .expect("every path was read by the caller");
            let text = SourceFile::from_text(source.path.clone(), trial.to_string());
            if let Err(ConfigError::Field { field, message, .. }) = Bridge::from_source(&text)
                && field.starts_with("site_facts")
            {
                return Err(CalibrationError::SiteBound {
                    file: source.path.clone(),
                    field: format!("calibration.parameters[{k}].{bound}"),
                    path: p.path.clone(),
                    value,
                    fact: format!("{field}: {message}"),
                });
            }
        }
    }
    Ok(())
}

/// As [`calibrate`], each target following the starting model's mode `references[k]` (an
/// index into its lowest `count` modes; `None`: unpaired), the modes `unscored` neither scored
/// nor penalised as spurious: a leave-one-out calibration keeps the full target set's pairing
/// and leaves the left-out mode free.
pub fn calibrate_following(
    source: &SourceFile,
    targets: &[TargetMode],
    references: (&[Option<usize>], &[usize]),
    count: usize,
    params: CalibrationParams,
) -> Result<Calibration, CalibrationError> {
    let bridge = Bridge::from_source(source)?;
    if bridge.calibration.is_empty() {
        return Err(CalibrationError::NoParameters);
    }
    let mut doc = parse_doc(source)?;
    let mut start = Vec::new();
    let mut paths = Vec::new();
    for p in &bridge.calibration {
        let path = FieldPath::parse(&p.path).map_err(|message| CalibrationError::Parameter {
            path: p.path.clone(),
            message,
        })?;
        let value = path.number(&doc).ok_or_else(|| CalibrationError::Parameter {
            path: p.path.clone(),
            message: "no numeric value at that path in the file (parameters of the parametric description or of [sections] / [materials] are reachable)".into(),
        })?;
        if !(value >= p.min() && value <= p.max()) {
            return Err(CalibrationError::Parameter {
                path: p.path.clone(),
                message: format!(
                    "the file's value {value} lies outside the bounds [{}, {}] ({} to {} times the nominal {})",
                    p.min(),
                    p.max(),
                    p.min_ratio,
                    p.max_ratio,
                    p.nominal
                ),
            });
        }
        start.push(value);
        paths.push(path);
    }
    check_bounds_against_site(source, &bridge, &doc, &paths)?;
    let bounds: Vec<(f64, f64)> = bridge
        .calibration
        .iter()
        .map(|p| (p.min().ln(), p.max().ln()))
        .collect();
    let to_values = |u: &[f64]| -> Vec<f64> {
        u.iter()
            .zip(&bounds)
            .map(|(ui, (lo, hi))| round_significant((lo + ui.clamp(0.0, 1.0) * (hi - lo)).exp(), 6))
            .collect()
    };
    let text_for = |values: &[f64], doc: &mut DocumentMut| -> String {
        for (path, v) in paths.iter().zip(values) {
            path.set(doc, Value::from(round_significant(*v, 6)))
                .expect("every path was read above");
        }
        doc.to_string()
    };
    let summary_of = |text: String| -> Option<Shaped> {
        let b = Bridge::from_source(&SourceFile::from_text(source.path.clone(), text)).ok()?;
        shaped(&b, count).ok()
    };
    let before = shaped(&bridge, count)?;
    let score =
        |trial: &Shaped| objective(targets, pair_by_shape(targets, references, trial, &before));
    let mut evaluations = 0;
    let mut eval = |u: &[f64]| -> f64 {
        evaluations += 1;
        let text = text_for(&to_values(u), &mut doc.clone());
        summary_of(text).map_or(1e6, |s| score(&s))
    };
    let u0: Vec<f64> = start
        .iter()
        .zip(&bounds)
        .map(|(v, (lo, hi))| ((v.ln() - lo) / (hi - lo)).clamp(0.0, 1.0))
        .collect();
    let mut best = u0.clone();
    let mut best_f = eval(&best);
    let budget = params.max_evaluations / (params.restarts + 1).max(1);
    for round in 0..=params.restarts {
        let step = 0.15 / (1.0 + round as f64);
        let (u, f) = nelder_mead(&mut eval, &best, step, budget, params.tolerance);
        if f < best_f {
            best = u;
            best_f = f;
        }
    }
    let values = to_values(&best);
    let calibrated_text = text_for(&values, &mut doc);
    let after_modes =
        summary_of(calibrated_text.clone()).ok_or_else(|| CalibrationError::Parameter {
            path: String::new(),
            message: "the calibrated model failed its modal analysis".into(),
        })?;
    Ok(Calibration {
        parameters: bridge
            .calibration
            .iter()
            .zip(start.iter().zip(&values))
            .map(|(p, (a, b))| ParameterOutcome {
                path: p.path.clone(),
                nominal: p.nominal,
                start: *a,
                calibrated: *b,
                min: p.min(),
                max: p.max(),
                at_bound: at_bound(*b, p.min(), p.max()),
            })
            .collect(),
        objective_before: score(&before),
        objective_after: score(&after_modes),
        before: pair_by_shape(targets, references, &before, &before).0,
        after: pair_by_shape(targets, references, &after_modes, &before).0,
        evaluations,
        calibrated_text,
    })
}

/// Every target's kind needs a computed mode of that kind among the starting model's modes: a
/// kind the model does not show cannot be matched by moving parameters (the error names the first
/// target of that kind by its line). Fewer modes of a kind than targets only costs the objective's
/// penalty: the calibration may bring them into the band.
fn check_targets_have_partners(
    targets: &[TargetMode],
    computed: &[ModeSummary],
) -> Result<(), CalibrationError> {
    for (k, t) in targets.iter().enumerate() {
        if computed.iter().all(|c| c.kind != t.kind) {
            let kind = t.kind.as_str();
            return Err(CalibrationError::Targets {
                file: t
                    .location
                    .clone()
                    .unwrap_or_else(|| format!("target {}", k + 1)),
                message: format!(
                    "field `kind`, value `{kind}` ({} Hz): the model has no {kind} mode among its \
                     lowest {}: no mode of its kind to pair with",
                    t.frequency_hz,
                    computed.len()
                ),
            });
        }
    }
    Ok(())
}

/// Nelder-Mead on [0, 1]^n (points clamped), deterministic.
fn nelder_mead(
    f: &mut impl FnMut(&[f64]) -> f64,
    start: &[f64],
    step: f64,
    budget: usize,
    tolerance: f64,
) -> (Vec<f64>, f64) {
    let n = start.len();
    let clamp = |x: Vec<f64>| -> Vec<f64> { x.into_iter().map(|v| v.clamp(0.0, 1.0)).collect() };
    let mut simplex: Vec<Vec<f64>> = vec![start.to_vec()];
    for i in 0..n {
        let mut x = start.to_vec();
        x[i] = if x[i] + step <= 1.0 {
            x[i] + step
        } else {
            x[i] - step
        };
        simplex.push(x);
    }
    let mut values: Vec<f64> = simplex.iter().map(|x| f(x)).collect();
    let mut used = n + 1;
    while used < budget {
        let mut order: Vec<usize> = (0..=n).collect();
        order.sort_by(|a, b| values[*a].total_cmp(&values[*b]));
        simplex = order.iter().map(|i| simplex[*i].clone()).collect();
        values = order.iter().map(|i| values[*i]).collect();
        if values[n] - values[0] < tolerance {
            break;
        }
        let centroid: Vec<f64> = (0..n)
            .map(|j| simplex[..n].iter().map(|x| x[j]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| {
            clamp(
                (0..n)
                    .map(|j| centroid[j] + t * (simplex[n][j] - centroid[j]))
                    .collect(),
            )
        };
        let reflected = along(-1.0);
        let fr = f(&reflected);
        used += 1;
        if fr < values[0] {
            let expanded = along(-2.0);
            let fe = f(&expanded);
            used += 1;
            if fe < fr {
                simplex[n] = expanded;
                values[n] = fe;
            } else {
                simplex[n] = reflected;
                values[n] = fr;
            }
        } else if fr < values[n - 1] {
            simplex[n] = reflected;
            values[n] = fr;
        } else {
            let contracted = if fr < values[n] {
                along(-0.5)
            } else {
                along(0.5)
            };
            let fc = f(&contracted);
            used += 1;
            if fc < values[n].min(fr) {
                simplex[n] = contracted;
                values[n] = fc;
            } else {
                for i in 1..=n {
                    simplex[i] = clamp(
                        (0..n)
                            .map(|j| simplex[0][j] + 0.5 * (simplex[i][j] - simplex[0][j]))
                            .collect(),
                    );
                    values[i] = f(&simplex[i]);
                    used += 1;
                }
            }
        }
    }
    let best = (0..=n)
        .min_by(|a, b| values[*a].total_cmp(&values[*b]))
        .unwrap_or(0);
    (simplex[best].clone(), values[best])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_inverse_variances_floored_and_of_mean_one() {
        // sd 0.002 and 0.004 (above the 0.001 floor): raw 1/4e-6 and 1/16e-6, ratio 4.
        let w = weights_from_spreads(&[0.002, 0.004]);
        assert!((w[0] / w[1] - 4.0).abs() < 1e-12 && (w[0] + w[1] - 2.0).abs() < 1e-12);
        // Below the floor, the floor.
        assert_eq!(weights_from_spreads(&[1e-6, 1e-3]), vec![1.0, 1.0]);
    }

    /// A calibrated second moment moves the section's rotary inertia unless the section states
    /// its mass polar moment: named then, silent once stated; other fields are never named.
    #[test]
    fn a_calibrated_moment_that_moves_mass_is_named() {
        let text = |stated: &str| {
            format!(
                "[sections.s]\narea_m2 = 0.02\nsecond_moment_y_m4 = 4e-5\nsecond_moment_z_m4 = 1e-5\n\
                 torsion_constant_m4 = 2e-5\n{stated}\n[calibration]\nparameters = [\n\
                 {{ path = \"sections.s.second_moment_z_m4\", nominal = 1e-5 }},\n\
                 {{ path = \"sections.s.torsion_constant_m4\", nominal = 2e-5 }},\n]\n"
            )
        };
        let raw = |t: String| -> RawBridge {
            SourceFile::from_text("t.toml", &t)
                .parse()
                .unwrap_or_else(|e| panic!("{e}"))
        };
        let lines = moments_moving_mass(&raw(text("")));
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(lines[0].starts_with("sections.s.second_moment_z_m4 is calibrated"));
        assert!(lines[0].contains("mass_polar_moment_m4"));
        assert!(moments_moving_mass(&raw(text("mass_polar_moment_m4 = 5e-5"))).is_empty());
    }
}
