//! The coupled step (issue 5) on the Wild Bridge at paper settings (dt = 0.001 s, U_b = 20 m/s,
//! 100 km/h, truck at mid-span), modal (the modes the 2 % agreement needs: all below 25 Hz, the
//! default) and direct (full FE model, 676 DOFs), each against a same-process baseline: one
//! product of the block's stiffness-like matrix with a vector (dense modal n x n; sparse K). And
//! a whole run at 60 km/h (the longest crossing): wind generation, integration, log writing.

use divan::Bencher;
use faer::Mat;
use wvbi::dynamics::{HhtParams, SystemMatrix};
use wvbi::model::modal::{self, ModalParams, ModeRequest};
use wvbi::simulate::coupled::{BridgeBlock, ContactGeometry, Coupled, DirectBlock, ModalBlock};
use wvbi::simulate::prepare::RunModel;
use wvbi::simulate::run::{contact_geometry, coupled_system};
use wvbi::simulate::run_config::DEFAULT_MODES_BELOW_HZ;
use wvbi::simulate::{ContactModel, EmbeddedFile, RunConfig, SimulationSettings, Solver};

fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    divan::main();
}

fn embedded(rel: &str) -> EmbeddedFile {
    let path = format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"));
    EmbeddedFile {
        text: std::fs::read_to_string(&path).unwrap(),
        file: path,
    }
}

fn config(speed_kmh: f64, solver: Solver) -> RunConfig {
    RunConfig {
        seed: 1,
        basic_wind_speed_mps: 20.0,
        vehicle_speed_kmh: speed_kmh,
        parameters: Default::default(),
        bridge: embedded("data/bridges/wild_bridge.toml"),
        vehicle: embedded("data/vehicles/high_sided_truck.toml"),
        wind: Default::default(),
        road: Default::default(),
        simulation: SimulationSettings {
            solver,
            ..SimulationSettings::default()
        },
    }
}

/// A coupled system with the truck at mid-span, after 200 steps (everything moving).
fn ready<B: BridgeBlock>(run: &RunModel, block: B) -> (Coupled<B>, ContactGeometry, Vec<f64>) {
    let params = HhtParams::default();
    let mut coupled = coupled_system(run, block, ContactModel::Guided, params).unwrap();
    let mut geometry = ContactGeometry::default();
    contact_geometry(run, 78.5, &mut geometry);
    let n = coupled.bridge.dim();
    let force = vec![0.0; n];
    let fv = run.truck_model.gravity;
    let x0 = run.truck_model.static_equilibrium().displacement;
    coupled.initialise(x0, &geometry, &force, &fv).unwrap();
    for _ in 0..200 {
        coupled
            .step(&geometry, (&force, &force), (&fv, &fv))
            .unwrap();
    }
    (coupled, geometry, force)
}

fn modal_block(run: &RunModel) -> ModalBlock {
    let modes = modal::solve(
        &run.model,
        ModeRequest::BelowHz(DEFAULT_MODES_BELOW_HZ),
        ModalParams::default(),
        |i| i.to_string(),
    )
    .unwrap();
    let w = run.wind.as_ref().unwrap();
    let r = &run.bridge.damping;
    ModalBlock::new(
        &modes.shapes,
        &modes.eigenvalues,
        (r.mass_coefficient_per_s, r.stiffness_coefficient_s),
        Some((w.aero.damping(), w.aero.stiffness())),
        HhtParams::default(),
    )
    .unwrap()
}

fn direct_block(run: &RunModel) -> DirectBlock {
    let w = run.wind.as_ref().unwrap();
    let r = &run.bridge.damping;
    let (c, k) = DirectBlock::matrices(
        &run.model.mass,
        &run.model.stiffness,
        (r.mass_coefficient_per_s, r.stiffness_coefficient_s),
        Some((w.aero.damping(), w.aero.stiffness())),
    );
    DirectBlock::new(
        &run.model.mass,
        &c,
        &k,
        &run.deck.dofs(&run.bridge, &run.model),
        HhtParams::default(),
    )
    .unwrap()
}

#[divan::bench]
fn modal_step(bencher: Bencher) {
    let run = RunModel::new(&config(100.0, Solver::Modal)).unwrap();
    let block = modal_block(&run);
    println!("modal: {} modes", block.modes());
    let (mut coupled, geometry, force) = ready(&run, block);
    let fv = run.truck_model.gravity;
    bencher.bench_local(|| {
        coupled
            .step(&geometry, (&force, &force), (&fv, &fv))
            .unwrap()
    });
}

#[divan::bench]
fn modal_baseline_dense_matvec(bencher: Bencher) {
    let run = RunModel::new(&config(100.0, Solver::Modal)).unwrap();
    let n = modal_block(&run).modes();
    let a = Mat::from_fn(n, n, |i, j| ((i * 7 + j) % 11) as f64);
    let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let mut y = vec![0.0; n];
    bencher.bench_local(|| a.mul_add(divan::black_box(&x), 1.0, &mut y));
}

#[divan::bench]
fn direct_step(bencher: Bencher) {
    let run = RunModel::new(&config(100.0, Solver::Direct)).unwrap();
    let (mut coupled, geometry, force) = ready(&run, direct_block(&run));
    let fv = run.truck_model.gravity;
    bencher.bench_local(|| {
        coupled
            .step(&geometry, (&force, &force), (&fv, &fv))
            .unwrap()
    });
}

#[divan::bench]
fn direct_baseline_sparse_matvec(bencher: Bencher) {
    let run = RunModel::new(&config(100.0, Solver::Direct)).unwrap();
    let k = &run.model.stiffness;
    let n = k.nrows();
    let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let mut y = vec![0.0; n];
    bencher.bench_local(|| k.mul_add(divan::black_box(&x), 1.0, &mut y));
}

#[divan::bench(sample_count = 5, sample_size = 1, args = ["modal", "direct"])]
fn whole_run_60kmh(bencher: Bencher, solver: &str) {
    let solver = if solver == "modal" {
        Solver::Modal
    } else {
        Solver::Direct
    };
    let mut c = config(60.0, solver);
    let dir = tempfile::tempdir().unwrap();
    // The first run fills the per-process mode cache (a sweep computes its bridge's modes once);
    // every measured run has a new seed, so its wind field is generated (not the cached one).
    wvbi::simulate::simulate_run(&c, &dir.path().join("warm.mcap")).unwrap();
    bencher.bench_local(|| {
        c.seed += 1;
        wvbi::simulate::simulate_run(&c, &dir.path().join("run.mcap")).unwrap();
    });
}

/// The Wild Bridge file with every `[arch_bridge]` element count times `factor` and the deck
/// element length divided by it (issue 10's convergence mesh).
fn refined_bridge_text(text: &str, factor: i64) -> String {
    let mut doc: toml_edit::DocumentMut = text.parse().unwrap();
    let arch = &mut doc["arch_bridge"];
    for key in ["arch_elements_per_bar", "column_elements", "pier_elements"] {
        let n = arch[key].as_integer().unwrap();
        arch[key] = toml_edit::value(n * factor);
    }
    let l = arch["deck_element_length_m"].as_float().unwrap();
    arch["deck_element_length_m"] = toml_edit::value(l / factor as f64);
    doc.to_string()
}

/// Issue 10, part 5: a modal run at 60 km/h on the shipped mesh against the same run on the 10x
/// mesh, in this process (the ratio is the target: at most 3). The wind points follow
/// `wind.structure_spacing_m`, not the mesh. `warm`: the bridge's modes cached (as in a sweep),
/// each run with a new seed (its wind field generated); `cold`: the modes computed too (the
/// bridge text made new for every run by a comment).
#[divan::bench(
    sample_count = 3,
    sample_size = 1,
    args = ["shipped/warm", "x10/warm", "shipped/cold", "x10/cold"]
)]
fn mesh_whole_run_60kmh(bencher: Bencher, case: &str) {
    let (mesh, modes) = case.split_once('/').unwrap();
    let mut c = config(60.0, Solver::Modal);
    if mesh == "x10" {
        c.bridge.text = refined_bridge_text(&c.bridge.text, 10);
    }
    let run = RunModel::new(&c).unwrap();
    println!(
        "{mesh}: {} nodes, {} DOFs, {} wind points",
        run.bridge.nodes.len(),
        run.model.dof_count(),
        run.wind.as_ref().unwrap().points.len()
    );
    drop(run);
    let dir = tempfile::tempdir().unwrap();
    wvbi::simulate::simulate_run(&c, &dir.path().join("warm.mcap")).unwrap();
    let text = c.bridge.text.clone();
    bencher.bench_local(|| {
        c.seed += 1;
        if modes == "cold" {
            c.bridge.text = format!("{text}\n# run {}\n", c.seed);
        }
        wvbi::simulate::simulate_run(&c, &dir.path().join("run.mcap")).unwrap();
    });
}
