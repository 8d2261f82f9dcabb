//! Layer 7, verify: [`log`] re-simulates a log from its embedded configuration and compares the
//! bytes; [`folder`] checks a whole run folder (manifest, logs, sweep tables rebuilt from the
//! parts, re-simulation).

pub mod folder;
pub mod log;
