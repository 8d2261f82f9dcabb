//! wvbi: wind-vehicle-bridge interaction.
//!
//! The library is layered from pure numerics up to IO; see ARCHITECTURE.md for the module map and
//! the rules on which module may depend on which. Numerics never do IO; typed errors (thiserror)
//! everywhere; panics only for bugs.

pub mod aero;
pub mod analysis;
pub mod climate;
pub mod config;
pub mod dynamics;
pub mod excitation;
pub mod kernels;
pub mod log;
pub mod model;
pub mod oma;
pub mod pipeline;
pub mod progress;
pub mod report;
pub mod rng;
pub mod sensitivity;
pub mod signal;
pub mod simulate;
pub mod table;
pub mod units;
pub mod vehicle;

/// The program version written into every log and table.
pub const PROGRAM_VERSION: &str = env!("CARGO_PKG_VERSION");

/// An error and its causes on one line, `error: cause: cause` (what the CLI prints), for errors
/// turned into text (failed-run rows, notes). Library errors display their own level only and
/// return their cause from `source()`, so a cause is printed once however the error is shown.
pub fn error_text(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut cause = error.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}
