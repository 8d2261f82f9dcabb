//! What is known of the site (`[site_facts]`): measured or published facts about the structure
//! (its total length, the arch span, the deck's height above the valley floor, the piers
//! standing on the ground), each a value with the tolerance its source allows. The model built
//! from the file must agree with every fact the file states; `wvbi calibrate` checks that every
//! parameter's bounds do too (`calibrate::check_bounds_against_site`), so a calibration cannot
//! reach a geometry the site rules out.
//!
//! ```toml
//! [site_facts]
//! total_length_m = { value = 157.0, tolerance = 0.5, source = "reference sheet" }
//! arch_span_m = { value = 70.0, tolerance = 0.5, source = "reference sheet" }
//! deck_above_valley_floor_m = { value = 40.0, tolerance = 5.0, source = "'about 40 m'" }
//! pier_base_above_ground_m = { value = 0.0, tolerance = 2.5, source = "ASSUMED: on the ground or a block" }
//! springing_above_ground_m = { value = 0.0, tolerance = 0.5, source = "ASSUMED: the arch springs at grade" }
//! ```
//!
//! Runs do not read the facts: the text a run embeds leaves the section out, as it does
//! `[uncertainty]` (`pipeline::spec::file_values::run_text`), so stating a fact moves no run id.

use super::input::{RawArchBridge, RawFact, RawSiteFacts};
use super::parts::{Deck, Node};
use super::site::Ground;
use crate::config::ConfigError;

/// The model's geometry that the facts are measured on.
pub(super) struct Measured<'a> {
    pub nodes: &'a [Node],
    pub deck: Option<&'a Deck>,
    pub ground: &'a Ground,
    pub arch: Option<&'a RawArchBridge>,
}

impl Measured<'_> {
    fn total_length_m(&self) -> Option<f64> {
        let d = self.deck?;
        let x = |i: usize| self.nodes[d.path[i]].x_m;
        Some(x(d.path.len() - 1) - x(0))
    }

    fn deck_above_valley_floor_m(&self) -> Option<f64> {
        let d = self.deck?;
        d.path
            .iter()
            .map(|&n| self.ground.height_m(self.nodes[n].x_m, self.nodes[n].z_m))
            .reduce(f64::max)
    }

    /// (the pier's x, its base's height above the ground) of every approach pier.
    fn pier_bases(&self) -> Option<Vec<(f64, f64)>> {
        let a = self.arch?;
        let heights = a
            .pier_heights_m
            .clone()
            .unwrap_or_else(|| vec![a.pier_height_m; a.pier_positions_m.len()]);
        Some(
            a.pier_positions_m
                .iter()
                .zip(heights)
                .map(|(&x, h)| (x, self.ground.height_m(x, a.pier_height_m - h)))
                .collect(),
        )
    }
}

impl Measured<'_> {
    /// (x, height above the ground) of the arch's two springings.
    fn springings(&self) -> Option<Vec<(f64, f64)>> {
        let a = self.arch?;
        let centre = a.deck_length_m / 2.0;
        let z = a.pier_height_m - a.deck_height_above_springing_m;
        Some(
            [centre - a.arch_span_m / 2.0, centre + a.arch_span_m / 2.0]
                .into_iter()
                .map(|x| (x, self.ground.height_m(x, z)))
                .collect(),
        )
    }
}

/// Checks the model against every stated fact: an error at `site_facts.<fact>` with the value
/// the model gives and the fact's range.
pub(super) fn check(
    facts: &RawSiteFacts,
    model: &Measured<'_>,
    err: &impl Fn(&str, String) -> ConfigError,
) -> Result<(), ConfigError> {
    let judge = |name: &str, fact: &RawFact, got: Option<f64>, what: String| {
        let at = format!("site_facts.{name}");
        if !(fact.value.is_finite() && fact.tolerance.is_finite() && fact.tolerance >= 0.0) {
            return Err(err(
                &at,
                format!(
                    "value {} tolerance {}: expected a finite value and a finite tolerance >= 0",
                    fact.value, fact.tolerance
                ),
            ));
        }
        let Some(got) = got else {
            return Err(err(
                &at,
                format!("the model has no {what} to measure: this fact needs it"),
            ));
        };
        if (got - fact.value).abs() > fact.tolerance {
            return Err(err(
                &at,
                format!(
                    "the model's {what} is {} m, outside the site's {} +- {} m{}",
                    round3(got),
                    fact.value,
                    fact.tolerance,
                    if fact.source.is_empty() {
                        String::new()
                    } else {
                        format!(" ({})", fact.source)
                    }
                ),
            ));
        }
        Ok(())
    };
    if let Some(f) = &facts.total_length_m {
        judge(
            "total_length_m",
            f,
            model.total_length_m(),
            "deck length".into(),
        )?;
    }
    if let Some(f) = &facts.arch_span_m {
        judge(
            "arch_span_m",
            f,
            model.arch.map(|a| a.arch_span_m),
            "arch span ([arch_bridge] arch_span_m)".into(),
        )?;
    }
    if let Some(f) = &facts.deck_above_valley_floor_m {
        judge(
            "deck_above_valley_floor_m",
            f,
            model.deck_above_valley_floor_m(),
            "deck's greatest height above the ground ([site])".into(),
        )?;
    }
    // A fact about several heights is judged at the point farthest from its value.
    let judge_farthest =
        |name: &str, f: &RawFact, heights: Option<Vec<(f64, f64)>>, point: &str| {
            let farthest = heights.and_then(|h| {
                h.into_iter()
                    .max_by(|a, b| (a.1 - f.value).abs().total_cmp(&(b.1 - f.value).abs()))
            });
            let what = match farthest {
                Some((x, _)) => format!("{point} at x = {x} m: its height above the ground"),
                None => format!("{point} ([arch_bridge])"),
            };
            judge(name, f, farthest.map(|w| w.1), what)
        };
    if let Some(f) = &facts.pier_base_above_ground_m {
        judge_farthest(
            "pier_base_above_ground_m",
            f,
            model.pier_bases(),
            "pier base",
        )?;
    }
    if let Some(f) = &facts.springing_above_ground_m {
        judge_farthest(
            "springing_above_ground_m",
            f,
            model.springings(),
            "arch springing",
        )?;
    }
    Ok(())
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}
