//! What a run records while it integrates, and the wind force it applies between wind steps:
//! the bridge's output rows (sidewalk, control points and the bridge file's sensors, each a
//! deck point of `DeckLine::points`) in block coordinates, the full-rate
//! series ([`Records`], decimated into the log by `run::write_log`), and the buffeting force,
//! linear in time between the two cached wind steps around t ([`Buffeting`]).
//!
//! The sidewalk rows of a block with fewer coordinates than rows (the modal block: 71 modes
//! against 2 x 80 rows on the paper's bridge) are applied after the decimation, not before: the
//! block's accelerations are recorded and decimated, then the rows are dotted with them at the
//! log rate only ([`Outputs::sidewalk_at_log_rate`]). Decimation is linear, so the values are
//! those of decimating the rows' series, up to rounding (log schema version 2; version 1
//! decimated the rows).

use crate::excitation::Component;
use crate::model::SensorDirection;
use crate::model::field::{SparseRow, dot};
use crate::signal::Decimator;
use crate::vehicle::{DOF_COUNT, TruckModel};

use super::coupled::{BridgeBlock, Coupled};
use super::prepare::RunModel;
use super::run_config::RunConfig;

/// A bridge output point: rows over reduced DOFs of its vertical and lateral displacement.
struct OutputPoint {
    vertical: SparseRow,
    lateral: SparseRow,
}

/// How the sidewalk is recorded at the integration rate (see the module documentation).
pub(super) enum SidewalkSeries {
    /// The rows' values, entry-major (vertical of every point, then lateral).
    Rows(Vec<Vec<f64>>),
    /// The block's accelerations, coordinate-major.
    Block(Vec<Vec<f64>>),
}

/// Recorded full-rate series, entry-major.
pub(super) struct Records {
    pub sidewalk: SidewalkSeries,
    pub control_acceleration: Vec<Vec<f64>>,
    pub control_displacement: Vec<Vec<f64>>,
    /// One series per sensor channel ([`crate::model::Deck::sensor_channels`]).
    pub sensor_acceleration: Vec<Vec<f64>>,
    pub seat: Vec<Vec<f64>>,
    pub body: Vec<Vec<f64>>,
    pub tyres: Vec<Vec<f64>>,
    pub position: Vec<f64>,
    pub wind: Vec<Vec<f64>>,
}

/// `n` empty series with room for `len` samples each.
fn series(n: usize, len: usize) -> Vec<Vec<f64>> {
    (0..n).map(|_| Vec::with_capacity(len)).collect()
}

impl Records {
    /// Empty series for `outputs`, with room for `len` samples each.
    pub fn new<B: BridgeBlock>(outputs: &Outputs<B>, len: usize) -> Records {
        Records {
            sidewalk: match outputs.sidewalk_block_dim {
                Some(dim) => SidewalkSeries::Block(series(dim, len)),
                None => SidewalkSeries::Rows(series(2 * outputs.sidewalk_rows.len(), len)),
            },
            control_acceleration: series(2 * outputs.control_rows.len(), len),
            control_displacement: series(2 * outputs.control_rows.len(), len),
            sensor_acceleration: series(outputs.sensor_rows.len(), len),
            seat: series(2, len),
            body: series(3 * DOF_COUNT, len),
            tyres: series(crate::vehicle::CONTACT_COUNT, len),
            position: Vec::with_capacity(len),
            wind: series(2, len),
        }
    }
}

/// The bridge's recorded points as rows of the block: the sidewalk nodes
/// ([`sidewalk_nodes`], at the sidewalk offset) and the deck's control points, vertical and
/// lateral each, with the control points' static wind deflection, and the deck's sensors (one
/// row per sensor channel: the vertical or lateral row of its deck point, as a control point's).
pub(super) struct Outputs<B: BridgeBlock> {
    sidewalk_rows: Vec<[B::Row; 2]>,
    /// The block's dimension when the sidewalk is recorded in block coordinates (fewer series
    /// than its rows), else none.
    sidewalk_block_dim: Option<usize>,
    control_rows: Vec<[B::Row; 2]>,
    control_static: Vec<[f64; 2]>,
    sensor_rows: Vec<B::Row>,
}

impl<B: BridgeBlock> Outputs<B> {
    pub fn new(config: &RunConfig, run: &RunModel, block: &B) -> Outputs<B> {
        let deck = run.bridge.deck.as_ref().expect("validated deck");
        let sidewalk_offset = deck.sidewalk_offset_m.unwrap_or(deck.half_width_m);
        let output_point = |x: f64, e: f64| {
            let p = run
                .deck
                .points(&run.bridge, &run.model, x, &[e])
                .expect("output points lie on the deck")
                .remove(0);
            OutputPoint {
                vertical: p.vertical,
                lateral: p.lateral,
            }
        };
        let sidewalk: Vec<OutputPoint> = sidewalk_nodes(config, run)
            .iter()
            .map(|n| output_point(run.bridge.nodes[*n].x_m, sidewalk_offset))
            .collect();
        let controls: Vec<OutputPoint> = deck
            .control_points
            .iter()
            .map(|c| output_point(c.x_m, c.offset_m))
            .collect();
        let sensors: Vec<SparseRow> = deck
            .sensor_channels()
            .map(|(s, direction)| {
                let p = output_point(s.x_m, s.offset_m);
                match direction {
                    SensorDirection::Vertical => p.vertical,
                    SensorDirection::Lateral => p.lateral,
                }
            })
            .collect();
        let block_row = |row: &SparseRow| {
            let mut out = B::Row::default();
            block.make_row(row, &mut out);
            out
        };
        let block_rows = |points: &[OutputPoint]| -> Vec<[B::Row; 2]> {
            points
                .iter()
                .map(|p| [block_row(&p.vertical), block_row(&p.lateral)])
                .collect()
        };
        let static_q = run.wind.as_ref().map(|w| w.static_deflection.clone());
        Outputs {
            sidewalk_rows: block_rows(&sidewalk),
            sidewalk_block_dim: (block.dim() < 2 * sidewalk.len()).then(|| block.dim()),
            control_rows: block_rows(&controls),
            control_static: controls
                .iter()
                .map(|p| match &static_q {
                    Some(q) => [dot(&p.vertical, q), dot(&p.lateral, q)],
                    None => [0.0, 0.0],
                })
                .collect(),
            sensor_rows: sensors.iter().map(block_row).collect(),
        }
    }

    /// Appends one sample of every series: the bridge's outputs from the state of `c`, the
    /// seat and body of the vehicle `tm`, the tyre forces, the position and the relative wind.
    pub fn record(
        &self,
        rec: &mut Records,
        c: &Coupled<B>,
        tm: &TruckModel,
        x_cg: f64,
        rel: [f64; 2],
    ) {
        let b = &c.bridge_state;
        match &mut rec.sidewalk {
            SidewalkSeries::Rows(series) => {
                let n = self.sidewalk_rows.len();
                self.sidewalk_dots(&c.bridge, &b.acceleration, |k, vertical, lateral| {
                    series[k].push(vertical);
                    series[n + k].push(lateral);
                });
            }
            SidewalkSeries::Block(series) => {
                for (s, a) in series.iter_mut().zip(&b.acceleration) {
                    s.push(*a);
                }
            }
        }
        let n = self.control_rows.len();
        for (k, rows) in self.control_rows.iter().enumerate() {
            let motion = [&b.acceleration[..], &b.displacement[..]];
            let [a0, u0] = c.bridge.row_dots(&rows[0], motion);
            let [a1, u1] = c.bridge.row_dots(&rows[1], motion);
            rec.control_acceleration[k].push(a0);
            rec.control_acceleration[n + k].push(a1);
            rec.control_displacement[k].push(self.control_static[k][0] + u0);
            rec.control_displacement[n + k].push(self.control_static[k][1] + u1);
        }
        for (s, row) in rec.sensor_acceleration.iter_mut().zip(&self.sensor_rows) {
            s.push(c.bridge.row_dot(row, &b.acceleration));
        }
        let vs = &c.vehicle_state;
        let seat = tm.seat_motion(&vs.acceleration);
        rec.seat[0].push(seat[0]);
        rec.seat[1].push(seat[1]);
        for j in 0..DOF_COUNT {
            rec.body[j].push(vs.displacement[j]);
            rec.body[DOF_COUNT + j].push(vs.velocity[j]);
            rec.body[2 * DOF_COUNT + j].push(vs.acceleration[j]);
        }
        for (i, f) in c.tyre_forces_n.iter().enumerate() {
            rec.tyres[i].push(*f);
        }
        rec.position.push(x_cg);
        rec.wind[0].push(rel[0]);
        rec.wind[1].push(rel[1]);
    }
}

impl<B: BridgeBlock> Outputs<B> {
    /// Every sidewalk row dotted with `x` (block coordinates): `put(point, vertical, lateral)`.
    /// Four points (eight rows) at a time, the rest one by one: the same dots, computed
    /// together (eight chains of additions keep the processor's adders busy).
    fn sidewalk_dots(&self, block: &B, x: &[f64], mut put: impl FnMut(usize, f64, f64)) {
        let n = self.sidewalk_rows.len();
        let quads = self.sidewalk_rows.chunks_exact(4);
        let rest = quads.remainder();
        for (q, rows) in quads.enumerate() {
            let values: [f64; 8] = block.rows_dot(std::array::from_fn(|r| &rows[r / 2][r % 2]), x);
            for (p, pair) in values.chunks_exact(2).enumerate() {
                put(4 * q + p, pair[0], pair[1]);
            }
        }
        for (p, rows) in rest.iter().enumerate() {
            let [vertical, lateral] = block.rows_dot([&rows[0], &rows[1]], x);
            put(n - rest.len() + p, vertical, lateral);
        }
    }

    /// The sidewalk's series at the log rate, entry-major (vertical of every point, then
    /// lateral): the rows' series decimated, or the block's accelerations decimated and then
    /// the rows applied (see the module documentation). The decimator holds the end values
    /// beyond the record's ends (the run starts and ends in a steady state).
    pub fn sidewalk_at_log_rate(
        &self,
        rec: &Records,
        block: &B,
        decimator: &Decimator,
    ) -> Vec<Vec<f64>> {
        match &rec.sidewalk {
            SidewalkSeries::Rows(series) => {
                series.iter().map(|s| decimator.decimate_held(s)).collect()
            }
            SidewalkSeries::Block(series) => {
                let logged: Vec<Vec<f64>> =
                    series.iter().map(|s| decimator.decimate_held(s)).collect();
                let samples = logged.first().map_or(0, Vec::len);
                // The block's state at each logged instant, then each row against eight
                // instants at once (a row read once for eight dots; the same bits as one
                // instant at a time: the products commute exactly).
                let states: Vec<Vec<f64>> = (0..samples)
                    .map(|m| logged.iter().map(|s| s[m]).collect())
                    .collect();
                let verticals = self.sidewalk_rows.iter().map(|[v, _]| v);
                let laterals = self.sidewalk_rows.iter().map(|[_, l]| l);
                verticals
                    .chain(laterals)
                    .map(|row| {
                        let mut out = Vec::with_capacity(samples);
                        let eights = states.chunks_exact(8);
                        let rest = eights.remainder();
                        for x in eights {
                            let values: [f64; 8] =
                                block.row_dots(row, std::array::from_fn(|i| &x[i][..]));
                            out.extend(values);
                        }
                        for x in rest {
                            out.push(block.row_dot(row, x));
                        }
                        out
                    })
                    .collect()
            }
        }
    }
}

/// The bridge's buffeting force in block coordinates between wind steps: the forces of the two
/// wind steps around the last time asked for, cached, and linear in time between them.
pub(super) struct Buffeting<'a> {
    run: &'a RunModel,
    /// [`buffeting_columns`].
    columns: Option<Vec<f64>>,
    /// The wind step of `pair.0`.
    index: usize,
    pair: (Vec<f64>, Vec<f64>),
    /// Scratch over reduced DOFs.
    reduced: Vec<f64>,
}

impl<'a> Buffeting<'a> {
    pub fn new<B: BridgeBlock>(run: &'a RunModel, block: &B) -> Buffeting<'a> {
        let mut reduced = vec![0.0; run.model.dof_count()];
        let columns = buffeting_columns(run, block);
        let pair = (
            buffeting(run, block, columns.as_deref(), 0, &mut reduced),
            buffeting(run, block, columns.as_deref(), 1, &mut reduced),
        );
        Buffeting {
            run,
            columns,
            index: 0,
            pair,
            reduced,
        }
    }

    /// The force at `t` into `out` (zero without wind).
    pub fn force_at<B: BridgeBlock>(&mut self, t: f64, block: &B, out: &mut [f64]) {
        let Some(wdt) = self.run.wind.as_ref().map(|w| w.field.grid.dt_s) else {
            out.fill(0.0);
            return;
        };
        let s = t / wdt;
        let i = s.floor() as usize;
        let (run, columns) = (self.run, self.columns.as_deref());
        if i != self.index {
            if i == self.index + 1 {
                let next = buffeting(run, block, columns, i + 1, &mut self.reduced);
                self.pair.0 = std::mem::replace(&mut self.pair.1, next);
            } else {
                self.pair = (
                    buffeting(run, block, columns, i, &mut self.reduced),
                    buffeting(run, block, columns, i + 1, &mut self.reduced),
                );
            }
            self.index = i;
        }
        let th = s - i as f64;
        for ((o, a), b) in out.iter_mut().zip(&self.pair.0).zip(&self.pair.1) {
            *o = (1.0 - th) * a + th * b;
        }
    }
}

/// The buffeting force per unit u and w at each wind point, in block coordinates (point-major,
/// `2 * dim` values per point), when summing them is cheaper than projecting the reduced force
/// at every wind step (a modal block: its dimension is far below the loaded DOFs, whose count
/// follows the mesh); `None` for the direct block.
fn buffeting_columns<B: BridgeBlock>(run: &RunModel, block: &B) -> Option<Vec<f64>> {
    let w = run.wind.as_ref()?;
    let (dim, n) = (block.dim(), w.points.len());
    if dim >= run.model.dof_count() / 2 {
        return None;
    }
    let mut columns = vec![0.0; 2 * dim * n];
    let mut unit = vec![0.0; n];
    let zero = vec![0.0; n];
    let mut reduced = vec![0.0; run.model.dof_count()];
    for p in 0..n {
        unit[p] = 1.0;
        for (k, (u, ww)) in [(&unit, &zero), (&zero, &unit)].into_iter().enumerate() {
            reduced.fill(0.0);
            w.aero.add_buffeting_force(u, ww, &mut reduced);
            let start = (2 * p + k) * dim;
            block.project_force(&reduced, &mut columns[start..start + dim]);
        }
        unit[p] = 0.0;
    }
    Some(columns)
}

/// The buffeting force (block coordinates) at wind step `i`.
fn buffeting<B: BridgeBlock>(
    run: &RunModel,
    block: &B,
    columns: Option<&[f64]>,
    i: usize,
    reduced: &mut [f64],
) -> Vec<f64> {
    let dim = block.dim();
    let mut out = vec![0.0; dim];
    if let Some(w) = &run.wind {
        let steps = w.field.grid.steps;
        let i = i % steps;
        let n = w.points.len();
        // The turbulence normal to the deck (the cosine rule): u, or u sin + v cos when skewed.
        let u: Vec<f64> = match w.mean_wind_axis {
            None => (0..n).map(|p| w.field.series(Component::U, p)[i]).collect(),
            Some([ex, ey]) => (0..n)
                .map(|p| {
                    ey * w.field.series(Component::U, p)[i]
                        + ex * w.field.series(Component::V, p)[i]
                })
                .collect(),
        };
        let ww: Vec<f64> = (0..n).map(|p| w.field.series(Component::W, p)[i]).collect();
        match columns {
            Some(columns) => {
                for (p, pair) in columns.chunks_exact(2 * dim).enumerate() {
                    let (cu, cw) = pair.split_at(dim);
                    for ((o, a), b) in out.iter_mut().zip(cu).zip(cw) {
                        *o += u[p] * a + ww[p] * b;
                    }
                }
            }
            None => {
                reduced.fill(0.0);
                w.aero.add_buffeting_force(&u, &ww, reduced);
                block.project_force(reduced, &mut out);
            }
        }
    }
    out
}

/// The deck path nodes the sidewalk channel records: at most `simulation.sidewalk_spacing_m`
/// apart along the path (every node of a mesh that fine), so that the output does not follow
/// the mesh.
pub(super) fn sidewalk_nodes(config: &RunConfig, run: &RunModel) -> Vec<usize> {
    let deck = run.bridge.deck.as_ref().expect("validated deck");
    let x: Vec<f64> = deck.path.iter().map(|n| run.bridge.nodes[*n].x_m).collect();
    let stations: Vec<f64> = x.iter().map(|v| v - x[0]).collect();
    deck.path
        .iter()
        .zip(crate::model::wind_points::thin(
            &stations,
            config.simulation.sidewalk_spacing_m,
        ))
        .filter_map(|(n, keep)| keep.then_some(*n))
        .collect()
}
