//! The bridge's wind forces (src/aero, paper eqs. 9-14) against hand values: static force and
//! buffeting totals on a straight deck beam, the single-mode aeroelastic damping and stiffness
//! changes (and a free-decay integration that measures the damping), the Wild Bridge's lumped
//! lengths and signs, and bad aerodynamic input.

use std::f64::consts::PI;
use std::fmt::Write;

use faer::Mat;
use wvbi::aero::{AeroError, BridgeAero};
use wvbi::config::SourceFile;
use wvbi::dynamics::{Hht, HhtParams, LinearSystem, SystemMatrix};
use wvbi::model::bridge::MemberGroup;
use wvbi::model::{self, Bridge, FeModel, ModalParams, ModeKind, ModeRequest, modal};
use wvbi::units::STANDARD_AIR_DENSITY_KGPM3 as RHO_AIR;

const WILD: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/bridges/wild_bridge.toml");

/// Coefficients of the test section: every one non-zero so that every term is exercised.
struct Coefficients {
    depth_m: f64,
    width_m: f64,
    drag: f64,
    lift: f64,
    moment: f64,
    drag_slope: f64,
    lift_slope: f64,
    moment_slope: f64,
    static_angle_deg: f64,
}

const SECTION: Coefficients = Coefficients {
    depth_m: 0.6,
    width_m: 12.0,
    drag: 1.3,
    lift: -0.08,
    moment: 0.03,
    drag_slope: 0.2,
    lift_slope: 4.5,
    moment_slope: 1.1,
    static_angle_deg: 0.0,
};

const LENGTH_M: f64 = 40.0;

fn aero_table(c: &Coefficients) -> String {
    format!(
        "[aerodynamics.deck]\nreference_depth_m = {}\nreference_width_m = {}\ndrag = {}\nlift = {}\n\
         moment = {}\ndrag_slope_per_rad = {}\nlift_slope_per_rad = {}\nmoment_slope_per_rad = {}\n\
         static_angle_deg = {}\nsource = \"test values\"\n",
        c.depth_m,
        c.width_m,
        c.drag,
        c.lift,
        c.moment,
        c.drag_slope,
        c.lift_slope,
        c.moment_slope,
        c.static_angle_deg
    )
}

/// A straight deck beam along x at z = 20 m in `n` elements, with the test section; `supported`:
/// simply supported (torsion fixed at both ends), else free (every DOF kept: totals are exact).
fn deck_beam_text(n: usize, supported: bool, c: &Coefficients) -> String {
    let mut s = String::from(
        "[materials.c]\nelastic_modulus_pa = 35e9\npoisson_ratio = 0.2\ndensity_kgpm3 = 2500.0\n\
         [sections.deck]\narea_m2 = 5.0\nsecond_moment_y_m4 = 0.5\nsecond_moment_z_m4 = 20.0\n\
         torsion_constant_m4 = 0.5\nnonstructural_mass_kgpm = 2000.0\n\
         nonstructural_rotary_inertia_kgm2pm = 30000.0\naero_class = \"deck\"\n\
         [deck]\nhalf_width_m = 6.0\n",
    );
    s.push_str(&aero_table(c));
    for i in 0..=n {
        writeln!(
            s,
            "[[nodes]]\nid = \"n{i}\"\nx_m = {}\ny_m = 0.0\nz_m = 20.0",
            LENGTH_M * i as f64 / n as f64
        )
        .unwrap();
    }
    for i in 0..n {
        writeln!(
            s,
            "[[members]]\nid = \"e{i}\"\nnodes = [\"n{i}\", \"n{}\"]\nsection = \"deck\"\nmaterial = \"c\"\ngroup = \"deck\"",
            i + 1
        )
        .unwrap();
    }
    if supported {
        writeln!(
            s,
            "[[supports]]\nnode = \"n0\"\nfixed = [\"ux\", \"uy\", \"uz\", \"rx\"]\n\
             [[supports]]\nnode = \"n{n}\"\nfixed = [\"uy\", \"uz\", \"rx\"]"
        )
        .unwrap();
    }
    s
}

fn bridge_of(text: &str) -> Bridge {
    Bridge::from_source(&SourceFile::from_text("beam.toml", text)).unwrap_or_else(|e| panic!("{e}"))
}

/// The model and the wind model in a uniform mean wind.
fn aero_of(bridge: &Bridge, speed_mps: f64) -> (FeModel, BridgeAero) {
    let model = model::assemble(bridge);
    let points = bridge.wind_points(5.0);
    let speeds = vec![speed_mps; points.len()];
    let aero = BridgeAero::new(bridge, &model, &points, &speeds, RHO_AIR).unwrap();
    (model, aero)
}

/// Sums of a reduced vector per global DOF (the model keeps every DOF: a free beam).
fn totals(model: &FeModel, reduced: &[f64]) -> [f64; 6] {
    let mut t = [0.0; 6];
    for (r, (_, dof)) in model.reduced_dofs.iter().enumerate() {
        t[*dof] += reduced[r];
    }
    t
}

fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * b.abs().max(1e-300),
        "{what}: {a} vs {b} (relative {:.3e})",
        (a - b).abs() / b.abs()
    );
}

fn quadratic_form(a: &impl SystemMatrix, x: &[f64]) -> f64 {
    let mut ax = vec![0.0; x.len()];
    a.mul_add(x, 1.0, &mut ax);
    x.iter().zip(&ax).map(|(p, q)| p * q).sum()
}

#[test]
fn static_force_totals_on_a_deck_beam_equal_the_hand_values() {
    let speed = 25.0;
    let c = &SECTION;
    let q = 0.5 * RHO_AIR * speed * speed;
    for angle_deg in [0.0, 4.0] {
        let coefficients = Coefficients {
            static_angle_deg: angle_deg,
            ..SECTION
        };
        let bridge = bridge_of(&deck_beam_text(10, false, &coefficients));
        let (model, aero) = aero_of(&bridge, speed);
        let t = totals(&model, aero.static_force());
        close(t[1], q * c.depth_m * c.drag * LENGTH_M, 1e-12, "drag (y)");
        close(t[2], q * c.width_m * c.lift * LENGTH_M, 1e-12, "lift (z)");
        // Nose-up moment M acts as -M about +x.
        close(
            t[3],
            -q * c.width_m * c.width_m * c.moment * LENGTH_M,
            1e-12,
            "torsion (rx)",
        );
        assert_eq!(t[0], 0.0, "no force along the deck");
        // Eq. 10 with a horizontal mean wind is the identity: a static angle changes nothing
        // but the angle the coefficients are read at (same coefficients, same forces).
        assert_eq!(
            bridge.aerodynamics["deck"].static_angle_rad,
            angle_deg.to_radians()
        );
        // Interior nodes: the per-length force times the element length; ends: half of it.
        let mid = bridge.node_index("n5").unwrap();
        let uy = model.dof_map[6 * mid + 1][0].0;
        close(
            aero.static_force()[uy],
            q * c.depth_m * c.drag * LENGTH_M / 10.0,
            1e-12,
            "nodal drag",
        );
    }
}

#[test]
fn buffeting_totals_for_uniform_turbulence_equal_eq_12b() {
    let (speed, u, w) = (18.0, 2.5, -1.2);
    let c = &SECTION;
    let bridge = bridge_of(&deck_beam_text(10, false, c));
    let (model, aero) = aero_of(&bridge, speed);
    let n = aero.point_count();
    let mut out = vec![0.0; model.dof_count()];
    aero.add_buffeting_force(&vec![u; n], &vec![w; n], &mut out);
    let k = 0.5 * RHO_AIR * speed * LENGTH_M;
    let (d, b) = (c.depth_m, c.width_m);
    let t = totals(&model, &out);
    close(
        t[1],
        k * (2.0 * d * c.drag * u + (d * c.drag_slope - b * c.lift) * w),
        1e-12,
        "y",
    );
    close(
        t[2],
        k * (2.0 * b * c.lift * u + (b * c.lift_slope + d * c.drag) * w),
        1e-12,
        "z",
    );
    close(
        t[3],
        -k * (2.0 * b * b * c.moment * u + b * b * c.moment_slope * w),
        1e-12,
        "rx",
    );
    // It adds: a second call doubles the force.
    aero.add_buffeting_force(&vec![u; n], &vec![w; n], &mut out);
    close(totals(&model, &out)[1], 2.0 * t[1], 1e-12, "accumulates");
}

/// The mode with the largest share of one global DOF kind (2 = uz, 3 = rx) among the computed ones.
fn mode_of(model: &FeModel, modes: &model::Modes, dof: usize) -> (Vec<f64>, f64) {
    let best = (0..modes.eigenvalues.len())
        .max_by(|a, b| {
            let share = |m: usize| {
                let phi: Vec<f64> = (0..model.dof_count())
                    .map(|i| modes.shapes[(i, m)])
                    .collect();
                let full = model.expand(&phi);
                let part: f64 = full.iter().skip(dof).step_by(6).map(|v| v * v).sum();
                let all: f64 = full
                    .chunks(6)
                    .map(|c| c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3])
                    .sum();
                part / all
            };
            share(*a).total_cmp(&share(*b)).then(b.cmp(a))
        })
        .unwrap();
    let phi = (0..model.dof_count())
        .map(|i| modes.shapes[(i, best)])
        .collect();
    (phi, modes.eigenvalues[best].sqrt())
}

/// Free decay of m q'' + c q' + k q = 0 from q = 1 by HHT (alpha = 0, dt = T/400): the damping
/// ratio from the logarithmic decrement of the parabola-interpolated peaks over `cycles` cycles.
fn measured_damping_ratio(m: f64, c: f64, k: f64, cycles: usize) -> f64 {
    let omega = (k / m).sqrt();
    let dt = 2.0 * PI / omega / 400.0;
    let system = LinearSystem::new(
        Mat::from_fn(1, 1, |_, _| m),
        Mat::from_fn(1, 1, |_, _| c),
        Mat::from_fn(1, 1, |_, _| k),
    )
    .unwrap();
    let mut hht = Hht::new(
        system,
        HhtParams {
            alpha: 0.0,
            time_step_s: dt,
        },
    )
    .unwrap();
    let mut state = hht.initial_state(vec![1.0], vec![0.0], &[0.0]).unwrap();
    let mut q = vec![1.0];
    hht.run(
        &mut state,
        400 * (cycles + 2),
        |_, f| f[0] = 0.0,
        |s| q.push(s.displacement[0]),
    )
    .unwrap();
    // Peaks (local maxima), refined by a parabola through the three samples.
    let mut peaks = Vec::new();
    for i in 1..q.len() - 1 {
        if q[i] > q[i - 1] && q[i] >= q[i + 1] {
            let (a, b, cc) = (q[i - 1], q[i], q[i + 1]);
            let denom = a - 2.0 * b + cc;
            let s = 0.5 * (a - cc) / denom;
            peaks.push(b - 0.25 * (a - cc) * s);
        }
    }
    assert!(peaks.len() > cycles, "{} peaks", peaks.len());
    let delta = (peaks[0] / peaks[cycles]).ln() / cycles as f64;
    delta / (4.0 * PI * PI + delta * delta).sqrt()
}

#[test]
fn single_mode_aeroelastic_damping_and_stiffness_equal_the_hand_values() {
    let n = 20;
    let c = &SECTION;
    let bridge = bridge_of(&deck_beam_text(n, true, c));
    let speed = 30.0;
    let (model, aero) = aero_of(&bridge, speed);
    let modes = modal::solve(&model, ModeRequest::Count(8), ModalParams::default(), |i| {
        model.dof_name(&bridge, i)
    })
    .unwrap();

    // Lumped lengths by hand: L/n inside, L/(2n) at the ends.
    let element = LENGTH_M / n as f64;
    let lumped = |node: usize| {
        if node == 0 || node == n {
            element / 2.0
        } else {
            element
        }
    };
    for ln in aero.loaded_nodes() {
        let i: usize = bridge.nodes[ln.node].id[1..].parse().unwrap();
        close(ln.lumped_length_m, lumped(i), 1e-12, "lumped length");
        assert_eq!(ln.mean_speed_mps, speed);
    }
    let node_value = |phi: &[f64], dof: usize| -> Vec<f64> {
        let full = model.expand(phi);
        (0..=n)
            .map(|i| full[6 * bridge.node_index(&format!("n{i}")).unwrap() + dof])
            .collect()
    };

    // First vertical mode: Delta zeta = (1/2 rho U B (C_L' + (D/B) C_D)) sum l h^2 / (2 omega).
    let (phi, omega) = mode_of(&model, &modes, 2);
    let h = node_value(&phi, 2);
    let sum_lh2: f64 = (0..=n).map(|i| lumped(i) * h[i] * h[i]).sum();
    let (d, b) = (c.depth_m, c.width_m);
    let hand =
        0.5 * RHO_AIR * speed * b * (c.lift_slope + d / b * c.drag) * sum_lh2 / (2.0 * omega);
    let c_ae = aero.damping();
    let delta_zeta = -quadratic_form(c_ae, &phi) / (2.0 * omega);
    close(delta_zeta, hand, 1e-10, "vertical mode Delta zeta");
    assert!(
        hand > 1e-3,
        "the test wind gives a visible damping change ({hand})"
    );
    // K_ae only acts on angles: no stiffness change in a vertical mode.
    assert!(quadratic_form(aero.stiffness(), &phi).abs() < 1e-12 * omega * omega);

    // Free decay of the single mode with the aeroelastic damping: the measured damping ratio is
    // zeta + Delta zeta. HHT alpha = 0 (trapezoidal) has no algorithmic dissipation; its relative
    // damping error is (omega dt)^2 / 6 = 4e-5 at 400 steps a period.
    let zeta = 0.005;
    let c_modal = 2.0 * zeta * omega - quadratic_form(c_ae, &phi);
    let k_modal = omega * omega - quadratic_form(aero.stiffness(), &phi);
    let measured = measured_damping_ratio(1.0, c_modal, k_modal, 10);
    let omega_dt = 2.0 * PI / 400.0;
    close(
        measured,
        zeta + hand,
        omega_dt * omega_dt / 6.0 + 1e-6,
        "measured damping ratio",
    );
    // Exactly: the trapezoidal rule maps the continuous root s to z = (1 + s h/2) / (1 - s h/2);
    // the decrement of z^n gives zeta_bar = -ln|z| / |ln z|.
    let z_total = zeta + hand;
    let (re, im) = (-z_total, (1.0 - z_total * z_total).sqrt()); // s / omega
    let half = 0.5 * omega_dt;
    let (nr, ni) = (1.0 + half * re, half * im);
    let (dr, di) = (1.0 - half * re, -half * im);
    let modulus = ((nr * nr + ni * ni) / (dr * dr + di * di)).sqrt();
    let argument = ni.atan2(nr) - di.atan2(dr);
    let zeta_bar = -modulus.ln() / (modulus.ln().powi(2) + argument * argument).sqrt();
    close(
        measured,
        zeta_bar,
        1e-6,
        "the integrator's exact discrete damping",
    );
    assert!(
        (measured - zeta).abs() > 0.3 * hand,
        "the wind's share is measured"
    );

    // First torsional mode: Delta omega^2 = -phi^T K_ae phi = -(1/2 rho U^2 B^2 C_M') sum l alpha^2.
    let (phi, omega_t) = mode_of(&model, &modes, 3);
    let alpha: Vec<f64> = node_value(&phi, 3).iter().map(|t| -t).collect();
    let sum_la2: f64 = (0..=n).map(|i| lumped(i) * alpha[i] * alpha[i]).sum();
    let hand = -(0.5 * RHO_AIR * speed * speed * b * b * c.moment_slope) * sum_la2;
    let delta_omega2 = -quadratic_form(aero.stiffness(), &phi);
    close(delta_omega2, hand, 1e-10, "torsional mode Delta omega^2");
    assert!(
        hand < 0.0 && -hand < omega_t * omega_t,
        "C_M' > 0 softens torsion"
    );
    // The torsional damping change: -phi^T C_ae phi = 1/2 rho U B^2 C_M' sum l h alpha = 0 for
    // pure torsion (no h), so it is zero too.
    assert!(quadratic_form(c_ae, &phi).abs() < 1e-9 * omega_t);
}

fn wild() -> Bridge {
    Bridge::from_source(&SourceFile::read(WILD).unwrap()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn wild_bridge_lumped_lengths_are_the_member_lengths_normal_to_the_wind() {
    let bridge = wild();
    let model = model::assemble(&bridge);
    let points = bridge.wind_points(5.0);
    let speeds: Vec<f64> = points.iter().map(|p| 20.0 + 0.1 * p.height_m).collect();
    let aero = BridgeAero::new(&bridge, &model, &points, &speeds, RHO_AIR).unwrap();
    let sum = |class: &str| -> f64 {
        aero.loaded_nodes()
            .iter()
            .filter(|n| n.class == class)
            .map(|n| n.lumped_length_m)
            .sum()
    };
    // Member lengths from the node coordinates, projected normal to y.
    let members = |groups: &[MemberGroup]| -> f64 {
        bridge
            .members
            .iter()
            .filter(|m| groups.contains(&m.group))
            .map(|m| {
                let (a, b) = (&bridge.nodes[m.nodes[0]], &bridge.nodes[m.nodes[1]]);
                ((b.x_m - a.x_m).powi(2) + (b.z_m - a.z_m).powi(2)).sqrt()
            })
            .sum()
    };
    close(sum("deck"), 157.0, 1e-12, "deck");
    close(sum("arch"), members(&[MemberGroup::Arch]), 1e-12, "arch");
    close(
        sum("pier"),
        members(&[MemberGroup::Pier, MemberGroup::Column]),
        1e-12,
        "pier and column",
    );
    // Every loaded node has its point's mean speed (a fully fixed node may lack a point).
    for ln in aero.loaded_nodes() {
        match ln.point {
            Some(p) => {
                assert_eq!(points[p].node, Some(ln.node));
                assert_eq!(ln.mean_speed_mps, speeds[p]);
            }
            None if ln.sources.is_empty() => assert!(bridge.fixed[ln.node].iter().all(|f| *f)),
            // A node off the deck without a point (below the ground: the folded piers of issue
            // 10 part 1): the nearest point up its member chain (tests/wind_terrain.rs).
            None if !bridge.deck.as_ref().unwrap().path.contains(&ln.node) => {
                let total: f64 = ln.sources.iter().map(|(_, w)| w).sum();
                assert!((total - 1.0).abs() < 1e-12, "{ln:?}");
            }
            // A deck node between deck points: the speed interpolated linearly in x.
            None => {
                assert_eq!(ln.sources.len(), 2, "{ln:?}");
                let x = bridge.nodes[ln.node].x_m;
                let [(a, wa), (b, wb)] = [ln.sources[0], ln.sources[1]];
                let (xa, xb) = (points[a].x_m, points[b].x_m);
                assert!(xa < x && x < xb && (wb - (x - xa) / (xb - xa)).abs() < 1e-12);
                assert!((wa + wb - 1.0).abs() < 1e-12);
                let u = wa * speeds[a] + wb * speeds[b];
                assert!((ln.mean_speed_mps - u).abs() < 1e-12 * u);
            }
        }
    }
    assert_eq!(aero.dof_count(), model.dof_count());

    // Along-wind turbulence only: B[:, u] = 2 F_s / U at every piece, so B (u, 0) = 2 u / U F_s
    // when U is uniform.
    let uniform = vec![25.0; points.len()];
    let aero = BridgeAero::new(&bridge, &model, &points, &uniform, RHO_AIR).unwrap();
    let mut out = vec![0.0; model.dof_count()];
    aero.add_buffeting_force(&vec![3.0; points.len()], &vec![0.0; points.len()], &mut out);
    let scale = aero
        .static_force()
        .iter()
        .map(|f| f.abs())
        .fold(0.0, f64::max);
    for (b, s) in out.iter().zip(aero.static_force()) {
        assert!((b - 2.0 * 3.0 / 25.0 * s).abs() <= 1e-12 * scale);
    }
}

#[test]
fn wild_bridge_wind_pushes_the_deck_leeward_and_softens_torsion() {
    let bridge = wild();
    let (model, modes, summary) =
        model::analyse_modes(&bridge, ModeRequest::Count(12), ModalParams::default()).unwrap();
    let points = bridge.wind_points(5.0);
    let at = |speed: f64| {
        let speeds = vec![speed; points.len()];
        BridgeAero::new(&bridge, &model, &points, &speeds, RHO_AIR).unwrap()
    };

    // Static deflection at mid-span: leeward.
    let aero = at(25.0);
    let u = modal::static_solve(&model, aero.static_force()).unwrap();
    let full = model.expand(&u);
    let path = &bridge.deck.as_ref().unwrap().path;
    let mid = *path
        .iter()
        .min_by(|a, b| {
            (bridge.nodes[**a].x_m - 78.5)
                .abs()
                .total_cmp(&(bridge.nodes[**b].x_m - 78.5).abs())
        })
        .unwrap();
    let uy = full[6 * mid + 1];
    assert!(uy > 0.0, "mid-span deck moves leeward: uy = {uy} m");
    // Every deck node moves leeward, but the abutment nodes held by the lateral guides
    // (1e10 N/m shear keys below the deck) stay put: there the guide's compliance and the
    // deck's roll about the bearing level leave a movement either way of well under 0.1 % of
    // mid-span's.
    for n in path {
        let uy_n = full[6 * n + 1];
        assert!(
            uy_n >= -1e-3 * uy,
            "deck node {}: uy = {uy_n} m windward (mid-span {uy} m)",
            bridge.nodes[*n].id
        );
    }

    // The first torsional mode: omega^2 - phi^T K_ae phi falls with U (C_M' > 0).
    let t = summary
        .iter()
        .find(|s| s.kind == ModeKind::Torsional)
        .expect("a torsional mode among the lowest 12");
    // ModeSummary::index counts from 1.
    let phi: Vec<f64> = (0..model.dof_count())
        .map(|i| modes.shapes[(i, t.index - 1)])
        .collect();
    let omega2 = modes.eigenvalues[t.index - 1];
    close(omega2.sqrt() / (2.0 * PI), t.frequency_hz, 1e-9, "the mode");
    let mut last = omega2;
    for speed in [10.0, 20.0, 30.0] {
        let aero = at(speed);
        let projected =
            quadratic_form(&model.stiffness, &phi) - quadratic_form(aero.stiffness(), &phi);
        assert!(
            projected < last,
            "torsional omega^2 {projected} at U = {speed} should be below {last}"
        );
        last = projected;
    }
    assert!(
        last > 0.5 * omega2,
        "a moderate change at 30 m/s: {last} vs {omega2}"
    );
}

fn bad(text: &str) -> String {
    match Bridge::from_source(&SourceFile::from_text("bad.toml", text)) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

fn assert_mentions(message: &str, parts: &[&str]) {
    for p in parts {
        assert!(message.contains(p), "`{message}` should mention `{p}`");
    }
}

#[test]
fn bad_aerodynamic_input_is_named_with_file_line_and_field() {
    let good = deck_beam_text(2, false, &SECTION);
    bridge_of(&good);

    // A used class without its table.
    let text = good.replace("[aerodynamics.deck]", "[aerodynamics.girder]");
    let e = bad(&text);
    let line = line_of(&text, "aero_class = \"deck\"");
    assert_mentions(
        &e,
        &[
            &format!("bad.toml:{line}:"),
            "sections.deck.aero_class",
            "section `deck`",
            "`deck`",
            "[aerodynamics.deck]",
        ],
    );
    // ... unless the class is "none".
    let text = good.replace("aero_class = \"deck\"", "aero_class = \"none\"");
    let b = bridge_of(&text);
    let (_, aero) = aero_of(&b, 20.0);
    assert!(aero.loaded_nodes().is_empty());
    assert!(aero.static_force().iter().all(|f| *f == 0.0));

    // Negative depth.
    let text = good.replace("reference_depth_m = 0.6", "reference_depth_m = -0.6");
    let e = bad(&text);
    let line = line_of(&text, "reference_depth_m = -0.6");
    assert_mentions(
        &e,
        &[
            &format!("bad.toml:{line}:"),
            "aerodynamics.deck.reference_depth_m",
            "-0.6",
            "positive",
        ],
    );
    // Non-finite width.
    let text = good.replace("reference_width_m = 12", "reference_width_m = inf");
    assert_mentions(
        &bad(&text),
        &["aerodynamics.deck.reference_width_m", "positive"],
    );

    // A NaN coefficient.
    let text = good.replace("lift_slope_per_rad = 4.5", "lift_slope_per_rad = nan");
    let e = bad(&text);
    let line = line_of(&text, "lift_slope_per_rad = nan");
    assert_mentions(
        &e,
        &[
            &format!("bad.toml:{line}:"),
            "aerodynamics.deck.lift_slope_per_rad",
            "NaN",
            "finite",
        ],
    );

    // An unknown key.
    let text = good.replace("lift_slope_per_rad = 4.5", "lift_slope = 4.5");
    let e = bad(&text);
    let line = line_of(&text, "lift_slope = 4.5");
    assert_mentions(
        &e,
        &[
            &format!("bad.toml:{line}:"),
            "aerodynamics.deck",
            "unknown field `lift_slope`",
            "lift_slope_per_rad",
        ],
    );

    // A missing coefficient.
    let text = good.replace("moment = 0.03\n", "");
    assert_mentions(
        &bad(&text),
        &["aerodynamics.deck", "missing field `moment`"],
    );

    // A static angle out of range.
    let text = good.replace("static_angle_deg = 0", "static_angle_deg = 95");
    assert_mentions(
        &bad(&text),
        &["aerodynamics.deck.static_angle_deg", "95", "(-90, 90)"],
    );
}

#[test]
fn bad_wind_inputs_are_errors_not_panics() {
    let bridge = bridge_of(&deck_beam_text(4, true, &SECTION));
    let model = model::assemble(&bridge);
    let points = bridge.wind_points(5.0);
    let speeds = vec![20.0; points.len()];
    let e = BridgeAero::new(&bridge, &model, &points, &speeds[1..], RHO_AIR).unwrap_err();
    assert!(matches!(e, AeroError::Length { .. }), "{e}");
    let mut negative = speeds.clone();
    negative[2] = -1.0;
    let e = BridgeAero::new(&bridge, &model, &points, &negative, RHO_AIR).unwrap_err();
    assert!(matches!(e, AeroError::MeanSpeed { point: 2, .. }), "{e}");
    let e = BridgeAero::new(&bridge, &model, &points, &speeds, f64::NAN).unwrap_err();
    assert!(matches!(e, AeroError::AirDensity(_)), "{e}");
    // A deck node whose point is missing takes the wind of the deck points around it ...
    let mut fewer = points.clone();
    let n2 = bridge.node_index("n2");
    fewer.remove(points.iter().position(|p| p.node == n2).unwrap());
    BridgeAero::new(&bridge, &model, &fewer, &speeds[1..], RHO_AIR).unwrap();
    // ... but a loaded node with neither its own point nor deck points around is an error.
    let off_deck: Vec<_> = points
        .iter()
        .filter(|p| p.node != n2 && p.group != wvbi::model::bridge::MemberGroup::Deck)
        .cloned()
        .collect();
    let e = BridgeAero::new(
        &bridge,
        &model,
        &off_deck,
        &speeds[..off_deck.len()],
        RHO_AIR,
    )
    .unwrap_err();
    assert!(matches!(&e, AeroError::MissingWindPoint { .. }), "{e}");
}
