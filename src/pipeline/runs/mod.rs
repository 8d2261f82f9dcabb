//! Layer 4, the runs: [`run_one`] simulates and analyses one run (skip, simulate, analyse,
//! parts, marker); [`parallel`] runs the selected runs in a rayon pool, a wind field's group at
//! a time; [`modes`] the `modes` table of each run's bridge; [`search`] the root search of the critical winds; [`synthetic`] completes runs without simulating (the scale tests and benchmarks).

pub mod modes;
pub mod parallel;
pub mod run_one;
pub mod search;
pub mod synthetic;
