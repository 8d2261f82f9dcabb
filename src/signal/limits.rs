//! Limit curves as data: `data/limits/*.csv`, parsed here from their text (the caller reads the
//! file), so that a user with a printed curve replaces a file, never code.
//!
//! Format of a band-rms limit curve:
//!
//! ```text
//! # source: ISO 2631:1978 fatigue-decreased proficiency, 1 min, vertical (human-vibration.md 4)
//! # status: recalled
//! # quantity: one-third-octave band rms acceleration, single axis
//! freq_hz,accel_mps2
//! 1,5.6
//! 4,2.8
//! ```
//!
//! Leading `#` lines are `key: value` metadata; `source` and `status` (verified, computed,
//! recalled, paper or unknown) are required. Then the column header `freq_hz,accel_mps2`, then
//! rows with strictly increasing positive frequencies and positive accelerations. Between
//! points the curve is interpolated linearly in log f - log a, which reproduces the power-law
//! pieces of the ISO curves exactly from their break points; outside the first and last point it
//! is undefined (`None`): a band outside the curve has no limit.
//!
//! Peak limits ([`PeakLimits`]): rows `axis,coefficient,f0_exponent` meaning
//! a_lim = coefficient x f0^exponent m/s2 (f0: the fundamental frequency in Hz), e.g.
//! vertical 0.5 sqrt(f0) (BS 5400), lateral 0.8 (IAP-11).

use super::bands::Band;

/// The confidence mark of a data file (as in the reference sheets).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Checked against a published source.
    Verified,
    /// Derived from a verified formula.
    Computed,
    /// The widely quoted value, not re-read from the printed source.
    Recalled,
    /// As used by the paper.
    Paper,
    /// Not established.
    Unknown,
}

impl Status {
    fn parse(s: &str) -> Option<Status> {
        Some(match s.trim().to_ascii_lowercase().as_str() {
            "verified" => Status::Verified,
            "computed" => Status::Computed,
            "recalled" => Status::Recalled,
            "paper" => Status::Paper,
            "unknown" => Status::Unknown,
            _ => return None,
        })
    }

    /// Its lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Status::Verified => "verified",
            Status::Computed => "computed",
            Status::Recalled => "recalled",
            Status::Paper => "paper",
            Status::Unknown => "unknown",
        }
    }
}

/// A malformed limit file: the file name, the 1-based line, what was found and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct LimitError {
    /// The file name given to the parser.
    pub file: String,
    /// 1-based line number (0: the file as a whole).
    pub line: usize,
    /// What is wrong and what was expected.
    pub message: String,
}

/// Metadata lines and the remaining (line number, text) rows of a limit file.
struct Parsed<'a> {
    source: String,
    status: Status,
    quantity: Option<String>,
    header: (usize, &'a str),
    rows: Vec<(usize, &'a str)>,
}

/// The metadata keys a header line may carry.
const KEYS: [&str; 3] = ["source", "status", "quantity"];

/// Splits `source: a; b; status: c` into (key, value) pairs: a `;` starts a new pair only when a
/// known key and `:` follow it, so values may contain `;` and `:`. Text before the first key is
/// free comment.
fn metadata_pairs(meta: &str) -> Vec<(String, String)> {
    let key_of = |part: &str| {
        let (k, _) = part.split_once(':')?;
        let k = k.trim().to_ascii_lowercase();
        KEYS.contains(&k.as_str()).then_some(k)
    };
    let mut pairs: Vec<(String, String)> = Vec::new();
    for part in meta.split(';') {
        match (key_of(part), pairs.last_mut()) {
            (Some(k), _) => {
                let value = part.split_once(':').map_or("", |(_, v)| v);
                pairs.push((k, value.trim().to_string()));
            }
            (None, Some((_, v))) => {
                v.push(';');
                v.push_str(part.trim_end());
            }
            (None, None) => {}
        }
    }
    pairs
}

fn parse_text<'a>(file: &str, text: &'a str) -> Result<Parsed<'a>, LimitError> {
    let err = |line: usize, message: String| LimitError {
        file: file.to_string(),
        line,
        message,
    };
    let mut source = None;
    let mut status = None;
    let mut quantity = None;
    let mut header = None;
    let mut rows = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim();
        if line.is_empty() {
            continue;
        }
        if let Some(meta) = line.strip_prefix('#') {
            if header.is_some() {
                continue; // a comment among the rows
            }
            for (key, value) in metadata_pairs(meta) {
                match key.as_str() {
                    "source" => source = Some(value),
                    "status" => {
                        status = Some(Status::parse(&value).ok_or_else(|| {
                            err(
                                line_no,
                                format!(
                                    "status {value:?}: expected verified, computed, recalled, paper or unknown"
                                ),
                            )
                        })?)
                    }
                    "quantity" => quantity = Some(value),
                    _ => {}
                }
            }
        } else if header.is_none() {
            header = Some((line_no, line));
        } else {
            rows.push((line_no, line));
        }
    }
    Ok(Parsed {
        source: source.ok_or_else(|| err(1, "missing '# source: ...' header line".into()))?,
        status: status.ok_or_else(|| err(1, "missing '# status: ...' header line".into()))?,
        quantity,
        header: header.ok_or_else(|| err(0, "no column header and no data".into()))?,
        rows,
    })
}

fn number(file: &str, line: usize, field: &str, what: &str) -> Result<f64, LimitError> {
    match field.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(LimitError {
            file: file.to_string(),
            line,
            message: format!("{what} {:?}: expected a finite number", field.trim()),
        }),
    }
}

fn expect_header(file: &str, (line, text): (usize, &str), columns: &str) -> Result<(), LimitError> {
    let got: Vec<&str> = text.split(',').map(str::trim).collect();
    let want: Vec<&str> = columns.split(',').collect();
    if got == want {
        Ok(())
    } else {
        Err(LimitError {
            file: file.to_string(),
            line,
            message: format!("column header {text:?}: expected {columns:?}"),
        })
    }
}

/// A limit curve of band rms acceleration against frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitCurve {
    /// The name it was parsed under (the file stem, by convention).
    pub name: String,
    /// Where the numbers come from.
    pub source: String,
    /// Their confidence mark.
    pub status: Status,
    /// What the curve limits, if the file says.
    pub quantity: Option<String>,
    /// Break-point frequencies, Hz, strictly increasing.
    pub freq_hz: Vec<f64>,
    /// Limit at each break point, m/s2 (before the multiplier).
    pub accel_mps2: Vec<f64>,
    /// A factor applied to every value (1 as read; e.g. an Irwin multiple of the base curve).
    pub multiplier: f64,
}

impl LimitCurve {
    /// Parses the text of a limit CSV (see the module docs for the format).
    pub fn parse_csv(name: &str, text: &str) -> Result<LimitCurve, LimitError> {
        let p = parse_text(name, text)?;
        expect_header(name, p.header, "freq_hz,accel_mps2")?;
        let mut freq_hz = Vec::with_capacity(p.rows.len());
        let mut accel_mps2 = Vec::with_capacity(p.rows.len());
        for (line, row) in p.rows {
            let err = |message: String| LimitError {
                file: name.to_string(),
                line,
                message,
            };
            let fields: Vec<&str> = row.split(',').collect();
            let [f, a] = fields.as_slice() else {
                return Err(err(format!(
                    "{row:?}: expected 2 fields freq_hz,accel_mps2"
                )));
            };
            let f = number(name, line, f, "freq_hz")?;
            let a = number(name, line, a, "accel_mps2")?;
            if f <= 0.0 || a <= 0.0 {
                return Err(err(format!(
                    "{row:?}: expected positive frequency and limit"
                )));
            }
            if freq_hz.last().is_some_and(|last| f <= *last) {
                return Err(err(format!(
                    "freq_hz {f}: expected strictly increasing frequencies"
                )));
            }
            freq_hz.push(f);
            accel_mps2.push(a);
        }
        if freq_hz.len() < 2 {
            return Err(LimitError {
                file: name.to_string(),
                line: 0,
                message: format!("{} data rows: expected at least 2", freq_hz.len()),
            });
        }
        Ok(LimitCurve {
            name: name.to_string(),
            source: p.source,
            status: p.status,
            quantity: p.quantity,
            freq_hz,
            accel_mps2,
            multiplier: 1.0,
        })
    }

    /// The name of the curve `name` scaled by `multiplier` (`iso2631_2_base_verticalx60`).
    pub fn scaled_name(name: &str, multiplier: f64) -> String {
        format!("{name}x{multiplier}")
    }

    /// The same curve times `multiplier` (e.g. Irwin's storm curves as a multiple of the
    /// ISO 2631-2 base curve); the name gets a `x{multiplier}` suffix.
    pub fn scaled(&self, multiplier: f64) -> LimitCurve {
        LimitCurve {
            name: LimitCurve::scaled_name(&self.name, multiplier),
            multiplier: self.multiplier * multiplier,
            ..self.clone()
        }
    }

    /// The limit at `freq_hz`, log-log interpolated; `None` outside the curve's range.
    pub fn at(&self, freq_hz: f64) -> Option<f64> {
        let (f, a) = (&self.freq_hz, &self.accel_mps2);
        if !(freq_hz >= f[0] && freq_hz <= f[f.len() - 1]) {
            return None;
        }
        let i = f.partition_point(|x| *x <= freq_hz).clamp(1, f.len() - 1);
        let t = (freq_hz / f[i - 1]).ln() / (f[i] / f[i - 1]).ln();
        Some(self.multiplier * a[i - 1] * (a[i] / a[i - 1]).powf(t))
    }
}

/// A band's limit and the ratio band rms / limit (`None` where the curve does not cover the
/// band's exact mid-band frequency).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitComparison {
    /// The limit at the band's exact mid-band frequency, m/s2.
    pub limit_mps2: Option<f64>,
    /// band rms / limit.
    pub ratio: Option<f64>,
}

/// Compares band rms values with a curve, each at its band's exact mid-band frequency.
pub fn compare_with_limit(
    band_rms_mps2: &[f64],
    bands: &[Band],
    curve: &LimitCurve,
) -> Vec<LimitComparison> {
    band_rms_mps2
        .iter()
        .zip(bands)
        .map(|(a, b)| {
            let limit_mps2 = curve.at(b.center_hz);
            LimitComparison {
                limit_mps2,
                ratio: limit_mps2.map(|l| a / l),
            }
        })
        .collect()
}

/// Peak acceleration limits of a deck, a_lim = coefficient x f0^exponent, per axis.
#[derive(Debug, Clone, PartialEq)]
pub struct PeakLimits {
    /// Where the numbers come from.
    pub source: String,
    /// Their confidence mark.
    pub status: Status,
    /// (axis, coefficient m/s2 / Hz^exponent, exponent).
    pub rules: Vec<(String, f64, f64)>,
}

impl PeakLimits {
    /// Parses `axis,coefficient,f0_exponent` rows (module docs).
    pub fn parse_csv(name: &str, text: &str) -> Result<PeakLimits, LimitError> {
        let p = parse_text(name, text)?;
        expect_header(name, p.header, "axis,coefficient,f0_exponent")?;
        let mut rules = Vec::new();
        for (line, row) in p.rows {
            let fields: Vec<&str> = row.split(',').map(str::trim).collect();
            let [axis, c, e] = fields.as_slice() else {
                return Err(LimitError {
                    file: name.to_string(),
                    line,
                    message: format!("{row:?}: expected 3 fields axis,coefficient,f0_exponent"),
                });
            };
            rules.push((
                axis.to_string(),
                number(name, line, c, "coefficient")?,
                number(name, line, e, "f0_exponent")?,
            ));
        }
        Ok(PeakLimits {
            source: p.source,
            status: p.status,
            rules,
        })
    }

    /// a_lim for `axis` ("vertical", "lateral") given the fundamental frequency f0 of that
    /// direction, m/s2; `None` for an axis the file does not name.
    pub fn limit_mps2(&self, axis: &str, f0_hz: f64) -> Option<f64> {
        self.rules
            .iter()
            .find(|(a, _, _)| a.eq_ignore_ascii_case(axis))
            .map(|(_, c, e)| c * f0_hz.powf(*e))
    }
}
