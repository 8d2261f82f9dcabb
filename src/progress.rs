//! Stage progress: what the long stages (pipeline, report) report and the CLI draws (bars). The
//! library draws nothing.

/// A pipeline stage, for progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Simulating runs.
    Simulate,
    /// Analysing logs.
    Analyze,
    /// Building the sweep tables.
    Aggregate,
    /// Drawing figures.
    Report,
}

impl Stage {
    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Simulate => "simulate",
            Stage::Analyze => "analyze",
            Stage::Aggregate => "aggregate",
            Stage::Report => "report",
        }
    }
}

/// Where stage progress goes (called from worker threads).
pub trait Progress: Sync {
    /// A stage starts with `total` items (some may be counted as done already: `done`).
    fn start(&self, _stage: Stage, _total: u64, _done: u64) {}
    /// `n` more items of a stage are done.
    fn advance(&self, _stage: Stage, _n: u64) {}
    /// A stage is over.
    fn finish(&self, _stage: Stage) {}
    /// A line for the user (a failed run).
    fn message(&self, _text: &str) {}
}

/// No progress output.
pub struct NoProgress;

impl Progress for NoProgress {}

/// Thread seconds a run spent in each phase; a sweep sums them over its runs (with N worker
/// threads the sum is up to N times the wall time). For profiling (`SweepSummary::phases_s`,
/// `benches/scale.rs`), never written into a log or a table.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct PhaseSeconds {
    /// The bridge and truck models: the bridge file parsed and assembled, the deck line, the
    /// bridge aerodynamics and the static wind deflection.
    pub bridge_setup: f64,
    /// The road roughness profile.
    pub road: f64,
    /// The turbulent wind field (Veers), or its cached copy.
    pub wind_field: f64,
    /// The bridge modes (cached per bridge) and the modal (or direct) system matrices.
    pub modal_setup: f64,
    /// The time integration of the coupled system.
    pub integration: f64,
    /// Writing the MCAP log.
    pub log_writing: f64,
    /// Analysing the log (reading it included).
    pub analysis: f64,
    /// Writing the run's table parts and marker.
    pub parts: f64,
}

impl PhaseSeconds {
    /// Adds `other`, phase by phase.
    pub fn add(&mut self, other: &PhaseSeconds) {
        for (a, b) in self.fields_mut().into_iter().zip(other.fields()) {
            *a += b;
        }
    }

    /// (name, seconds) in the order of a run.
    pub fn named(&self) -> [(&'static str, f64); 8] {
        let v = self.fields();
        [
            ("bridge setup", v[0]),
            ("road", v[1]),
            ("wind field", v[2]),
            ("modal setup", v[3]),
            ("integration", v[4]),
            ("log writing", v[5]),
            ("analysis", v[6]),
            ("parts", v[7]),
        ]
    }

    fn fields(&self) -> [f64; 8] {
        [
            self.bridge_setup,
            self.road,
            self.wind_field,
            self.modal_setup,
            self.integration,
            self.log_writing,
            self.analysis,
            self.parts,
        ]
    }

    fn fields_mut(&mut self) -> [&mut f64; 8] {
        [
            &mut self.bridge_setup,
            &mut self.road,
            &mut self.wind_field,
            &mut self.modal_setup,
            &mut self.integration,
            &mut self.log_writing,
            &mut self.analysis,
            &mut self.parts,
        ]
    }
}

/// Seconds since `*since`, which moves to now: the time of the phase that just ended.
pub fn lap_s(since: &mut std::time::Instant) -> f64 {
    let now = std::time::Instant::now();
    let s = now.duration_since(*since).as_secs_f64();
    *since = now;
    s
}
