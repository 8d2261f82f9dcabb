//! Terrain-aware wind exposure and the wind resolution (issue 10, parts 3 and 5):
//! - every wind point's mean speed, sigmas and spectra are the EN 1991-1-4 profile's values at
//!   its own height above the ground beneath it (hand values, reference/wind.md section 1-2);
//! - on the Wild Bridge the arch-span deck points are windier than the approach-span ones;
//! - the flat datum stays available; a bad ground profile is an error naming file, line, field
//!   and value;
//! - the wind points follow a spacing along the member chains, not the mesh, and the nodes
//!   between points are loaded from them exactly for a wind linear along the chains.

use wvbi::aero::BridgeAero;
use wvbi::config::SourceFile;
use wvbi::excitation::Component;
use wvbi::excitation::wind_config::WindConfig;
use wvbi::model::bridge::MemberGroup;
use wvbi::model::wind_points::{DEFAULT_STRUCTURE_SPACING_M, WindResolution};
use wvbi::model::{self, Bridge};

const RHO_AIR: f64 = 1.226;

/// A 40 m deck at z = 30 m on 5 m elements, and a pier at x = 20 m from the ground (z = 0) up to
/// the deck on 5 m elements; `site` is the `[site]` table's body.
fn bridge_text(site: &str) -> String {
    let mut s = String::from(
        "[materials.c]\nelastic_modulus_pa = 35e9\npoisson_ratio = 0.2\ndensity_kgpm3 = 2500.0\n\
         [sections.deck]\narea_m2 = 5.0\nsecond_moment_y_m4 = 0.5\nsecond_moment_z_m4 = 20.0\n\
         torsion_constant_m4 = 0.5\naero_class = \"deck\"\n\
         [sections.pier]\narea_m2 = 4.0\nsecond_moment_y_m4 = 2.0\nsecond_moment_z_m4 = 2.0\n\
         torsion_constant_m4 = 1.0\naero_class = \"pier\"\n\
         [aerodynamics.deck]\nreference_depth_m = 0.6\nreference_width_m = 12.0\ndrag = 1.3\n\
         lift = -0.1\nmoment = 0.02\ndrag_slope_per_rad = 0.0\nlift_slope_per_rad = 4.5\n\
         moment_slope_per_rad = 1.0\n\
         [aerodynamics.pier]\nreference_depth_m = 1.2\nreference_width_m = 4.0\ndrag = 1.4\n\
         lift = 0.0\nmoment = 0.0\ndrag_slope_per_rad = 0.0\nlift_slope_per_rad = 0.0\n\
         moment_slope_per_rad = 0.0\n\
         [deck]\nhalf_width_m = 6.0\n",
    );
    s.push_str(&format!("[site]\n{site}\n"));
    for i in 0..=8 {
        s.push_str(&format!(
            "[[nodes]]\nid = \"d{i}\"\nx_m = {}\ny_m = 0.0\nz_m = 30.0\n",
            5.0 * i as f64
        ));
    }
    for j in 0..6 {
        s.push_str(&format!(
            "[[nodes]]\nid = \"p{j}\"\nx_m = 20.0\ny_m = 0.0\nz_m = {}\n",
            5.0 * j as f64
        ));
    }
    for i in 0..8 {
        s.push_str(&format!(
            "[[members]]\nid = \"e{i}\"\nnodes = [\"d{i}\", \"d{}\"]\nsection = \"deck\"\n\
             material = \"c\"\ngroup = \"deck\"\n",
            i + 1
        ));
    }
    for j in 0..6 {
        let top = if j == 5 {
            "d4".to_string()
        } else {
            format!("p{}", j + 1)
        };
        s.push_str(&format!(
            "[[members]]\nid = \"q{j}\"\nnodes = [\"p{j}\", \"{top}\"]\nsection = \"pier\"\n\
             material = \"c\"\ngroup = \"pier\"\n"
        ));
    }
    s.push_str(
        "[[supports]]\nnode = \"p0\"\nfixed = [\"all\"]\n\
         [[supports]]\nnode = \"d0\"\nfixed = [\"ux\", \"uy\", \"uz\", \"rx\"]\n\
         [[supports]]\nnode = \"d8\"\nfixed = [\"uy\", \"uz\", \"rx\"]\n",
    );
    s
}

const VALLEY: &str = "ground_profile = [[0.0, 28.5], [10.0, 10.0], [20.0, 0.0], [40.0, 25.0]]";

fn bridge(site: &str) -> Result<Bridge, wvbi::config::ConfigError> {
    Bridge::from_source(&SourceFile::from_text("bridge.toml", bridge_text(site)))
}

/// The wind configuration of `bridge_text(site)`'s points at U_b = 25 m/s, category II.
fn wind_config(site: &str) -> WindConfig {
    let text = "seed = 1\n[time]\ndt_s = 0.1\nsteps = 1024\n[mean_wind]\nterrain = \"II\"\n\
                basic_speed_mps = 25.0\n[points]\nbridge = { file = \"bridge.toml\" }\n";
    WindConfig::from_source_with(&SourceFile::from_text("wind.toml", text), |_| bridge(site))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Hand values, EN 1991-1-4 eqs. 4.3-4.5 (category II: z0 = 0.05 m, z_min = 2 m, k_r = 0.19,
/// c_o = 1), U_b = 25 m/s: U(h) = 0.19 ln(max(h, 2) / 0.05) 25; the heights from the profile by
/// hand: ground 28.5, 19.25, 10, 5, 0, 6.25, 12.5, 18.75, 25 m under the deck points x = 0, 5,
/// ..., 40 m (deck at 30 m).
const DECK_HEIGHT_SPEED: [(f64, f64, f64); 9] = [
    (0.0, 1.5, 17.5222), // below z_min: U(2 m) = 4.75 ln 40
    (5.0, 10.75, 25.5105),
    (10.0, 20.0, 28.4595),
    (15.0, 25.0, 29.5194),
    (20.0, 30.0, 30.3854),
    (25.0, 23.75, 29.2757),
    (30.0, 17.5, 27.8252),
    (35.0, 11.25, 25.7265),
    (40.0, 5.0, 21.8746),
];
/// The pier's nodes above the ground at x = 20 m (z = 0): heights 5 ... 25 m.
const PIER_HEIGHT_SPEED: [(f64, f64); 5] = [
    (5.0, 21.8746),
    (10.0, 25.1670),
    (15.0, 27.0930),
    (20.0, 28.4595),
    (25.0, 29.5194),
];

#[test]
fn each_point_has_the_profile_values_at_its_own_height() {
    let cfg = wind_config(VALLEY);
    let spec = &cfg.spec;
    // Deck points first (x = 0 ... 40 m), then the pier nodes above ground; the positions are
    // above the profile's lowest point (z = 0 here), so they are the bridge's z.
    assert_eq!(spec.point_count(), 9 + 5);
    for (i, (x, _h, u)) in DECK_HEIGHT_SPEED.iter().enumerate() {
        assert_eq!(spec.points_m[i], [*x, 0.0, 30.0]);
        let got = spec.mean_speed_mps[i];
        assert!((got - u).abs() < 1e-3, "deck x = {x}: U = {got}, hand {u}");
    }
    for (k, (z, u)) in PIER_HEIGHT_SPEED.iter().enumerate() {
        let i = 9 + k;
        assert_eq!(spec.points_m[i], [20.0, 0.0, *z]);
        let got = spec.mean_speed_mps[i];
        assert!((got - u).abs() < 1e-3, "pier z = {z}: U = {got}, hand {u}");
    }
    // sigma_u = I_u U = k_r U_b = 4.75 m/s at every height (z_min included), sigma_v = 0.75
    // sigma_u, sigma_w = 0.5 sigma_u (the paper's ratios).
    for s in &spec.sigma_mps {
        for (got, hand) in s.iter().zip([4.75, 3.5625, 2.375]) {
            assert!((got - hand).abs() < 1e-9, "sigma {got}, hand {hand}");
        }
    }
    // The spectra use each point's own U: S_u(1 Hz) = A L/U sigma^2 / (1 + 1.5 A f L/U)^(5/3)
    // with A = 6.8, L = 100 m (hand: 0.97340 at x = 0, 1.37644 at x = 20 m).
    for (i, hand) in [(0, 0.973_403), (4, 1.376_444)] {
        let got = spec.psd(Component::U, i, 1.0);
        assert!(
            (got - hand).abs() < 1e-5,
            "S_u at point {i}: {got}, hand {hand}"
        );
    }
    // The resolved configuration keeps the heights: it reproduces the field alone.
    let again =
        WindConfig::from_source(&SourceFile::from_text("r.toml", cfg.resolved_toml.clone()))
            .unwrap();
    assert_eq!(again.spec, cfg.spec);
}

#[test]
fn the_flat_datum_stays_available() {
    let spec = wind_config("ground_z_m = 0.0").spec;
    // Every deck point 30 m above the flat ground: U = 4.75 ln 600.
    for i in 0..9 {
        assert!((spec.mean_speed_mps[i] - 30.3854).abs() < 1e-3);
    }
    // No [site] at all: a flat ground at z = 0.
    let text = bridge_text("").replace("[site]\n", "");
    let b = Bridge::from_source(&SourceFile::from_text("b.toml", text)).unwrap();
    assert!(b.wind_points(5.0).iter().all(|p| p.height_m == p.z_m));
}

fn wild_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/bridges/wild_bridge.toml"
    ))
    .unwrap()
}

/// The file's assumed valley, by hand (data/bridges/wild_bridge.toml `[site]`): ground z at x,
/// linear through the profile's points and, under each pier, its base (deck axis `pier_height_m`
/// less the pier's height) less its footing.
fn wild_ground_z_m(x: f64) -> f64 {
    let raw: toml::Value = toml::from_str(&wild_text()).unwrap();
    let floats = |v: &toml::Value| -> Vec<f64> {
        (v.as_array().unwrap().iter())
            .map(|f| f.as_float().unwrap())
            .collect()
    };
    let arch = &raw["arch_bridge"];
    let deck_z = arch["pier_height_m"].as_float().unwrap();
    let (heights, positions) = (
        floats(&arch["pier_heights_m"]),
        floats(&arch["pier_positions_m"]),
    );
    let footings = floats(&raw["site"]["pier_footings_m"]);
    let mut p: Vec<(f64, f64)> = (raw["site"]["ground_profile"].as_array().unwrap().iter())
        .map(|q| {
            let q = floats(q);
            (q[0], q[1])
        })
        .chain((0..heights.len()).map(|i| (positions[i], deck_z - heights[i] - footings[i])))
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    let k = p.iter().rposition(|q| q.0 <= x).unwrap().min(p.len() - 2);
    let ((xa, za), (xb, zb)) = (p[k], p[k + 1]);
    za + (zb - za) * (x - xa) / (xb - xa)
}

/// The Wild Bridge's run model at U_b = 20 m/s with `wind` settings.
fn wild_run(wind: wvbi::simulate::WindSettings) -> wvbi::simulate::prepare::RunModel {
    use wvbi::simulate::{EmbeddedFile, RunConfig, prepare::RunModel};
    let vehicle = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/vehicles/high_sided_truck.toml"
    );
    let config = RunConfig {
        seed: 3,
        basic_wind_speed_mps: 20.0,
        vehicle_speed_kmh: 60.0,
        parameters: Default::default(),
        bridge: EmbeddedFile {
            file: "wild_bridge.toml".into(),
            text: wild_text(),
        },
        vehicle: EmbeddedFile {
            file: vehicle.into(),
            text: std::fs::read_to_string(vehicle).unwrap(),
        },
        wind,
        road: Default::default(),
        simulation: Default::default(),
    };
    RunModel::new(&config).unwrap_or_else(|e| panic!("{e}"))
}

/// `[wind] exposure = "valley_floor"`: every point's height is its z above the valley floor
/// (z = -15 m, the profile's lowest point), by hand, whatever the slope beneath it; the deck
/// 40 m up everywhere, so its abutment points take U(40 m), not U(z_min).
#[test]
fn the_valley_floor_exposure_measures_every_height_from_the_floor() {
    let run = wild_run(wvbi::simulate::WindSettings {
        exposure: wvbi::simulate::Exposure::ValleyFloor,
        ..Default::default()
    });
    let wind = run.wind.as_ref().unwrap();
    for (i, p) in wind.points.iter().enumerate() {
        let h = p.z_m + 15.0;
        assert!((p.height_m - h).abs() < 1e-9, "{p:?}: height by hand {h}");
        let u = 0.19 * (h.max(2.0) / 0.05).ln() * 20.0;
        let got = wind.field.mean_speed_mps[i];
        assert!((got - u).abs() < 1e-9 * u, "{p:?}: U = {got}, by hand {u}");
    }
    for x in [-20.0, 177.0] {
        let end = wind.deck_line.mean_speed_mps(&wind.field, x);
        assert!((end - 25.4013).abs() < 1e-3, "platform at x = {x}: {end}");
    }
}

#[test]
fn wild_bridge_arch_span_deck_is_windier_than_the_approach_spans() {
    let run = wild_run(Default::default());
    let wind = run.wind.as_ref().unwrap();
    let mut arch = Vec::new();
    let mut approach = Vec::new();
    for (i, p) in wind.points.iter().enumerate() {
        // Each point's mean speed: the profile at its height above the valley beneath it, by
        // hand: U = 0.19 ln(max(h, 2) / 0.05) U_b.
        let h = p.z_m - wild_ground_z_m(p.x_m);
        assert!((p.height_m - h).abs() < 1e-9, "{p:?}: height by hand {h}");
        let u = 0.19 * (h.max(2.0) / 0.05).ln() * 20.0;
        let got = wind.field.mean_speed_mps[i];
        assert!((got - u).abs() < 1e-9 * u, "{p:?}: U = {got}, by hand {u}");
        if p.group == MemberGroup::Deck {
            if p.x_m > 43.5 && p.x_m < 113.5 {
                arch.push(got);
            } else if p.x_m < 43.5 || p.x_m > 113.5 {
                approach.push(got);
            }
        }
    }
    let min_arch = arch.iter().copied().fold(f64::INFINITY, f64::min);
    let max_approach = approach.iter().copied().fold(0.0, f64::max);
    assert!(
        arch.len() > 10 && approach.len() > 10 && min_arch > max_approach,
        "arch span {min_arch} m/s (min of {}), approach spans {max_approach} m/s (max of {})",
        arch.len(),
        approach.len()
    );
    // The abutments (and the approach platforms beyond them, which take their wind) sit 2 m
    // above the ground: U(z_min) = 0.19 ln 40 * 20 = 14.018 m/s; no deck point above the crown's
    // 40 m: U(40 m) = 0.19 ln 800 * 20 = 25.401 m/s.
    for x in [-20.0, 177.0] {
        let end = wind.deck_line.mean_speed_mps(&wind.field, x);
        assert!((end - 14.0178).abs() < 1e-3, "platform at x = {x}: {end}");
    }
    assert!(arch.iter().all(|u| *u <= 25.4013 + 1e-9));
    // Veers with U_m of each pair varying with height: the coherence matrix is not positive
    // definite at the lowest bins only, where the eigenvalue-clipping fallback is used (reported).
    assert!(
        wind.field.fallbacks.iter().all(|f| f.freq_hz < 0.05),
        "{:?}",
        wind.field.fallbacks
    );
}

fn error_of(site: &str) -> String {
    match bridge(site) {
        Ok(_) => panic!("accepted [site] {site}"),
        Err(e) => e.to_string(),
    }
}

/// The line of `[site]`'s profile in `bridge_text`.
fn site_line() -> usize {
    bridge_text(VALLEY)
        .lines()
        .position(|l| l.starts_with("ground_profile"))
        .unwrap()
        + 1
}

#[test]
fn bad_ground_profiles_name_file_line_field_and_value() {
    let line = format!("bridge.toml:{}:", site_line());
    let cases: [(&str, &[&str]); 6] = [
        // Does not cover the deck (x = 0 ... 40 m).
        (
            "ground_profile = [[1.0, 0.0], [40.0, 0.0]]",
            &[
                "site.ground_profile[0]",
                "x = 1 m",
                "`d0`",
                "cover the deck",
            ],
        ),
        (
            "ground_profile = [[0.0, 0.0], [39.0, 0.0]]",
            &["site.ground_profile[1]", "x = 39 m", "`d8`"],
        ),
        // Not increasing in x.
        (
            "ground_profile = [[0.0, 0.0], [20.0, 0.0], [20.0, 5.0], [40.0, 0.0]]",
            &["site.ground_profile[2]", "x = 20 m", "increasing"],
        ),
        // Above a deck point: a node, and a vertex between two nodes.
        (
            "ground_profile = [[0.0, 0.0], [5.0, 30.0], [40.0, 0.0]]",
            &["site.ground_profile[1]", "z = 30 m", "`d1`"],
        ),
        (
            "ground_profile = [[0.0, 0.0], [12.5, 31.0], [40.0, 0.0]]",
            &["site.ground_profile[1]", "z = 31 m", "`d2` and `d3`"],
        ),
        (
            "ground_profile = [[0.0, 0.0]]",
            &["site.ground_profile", "1 point", "two"],
        ),
    ];
    for (site, expected) in cases {
        let e = error_of(site);
        assert!(e.starts_with(&line), "{site}: {e} (expected {line})");
        for text in expected {
            assert!(e.contains(text), "{site}: `{e}` lacks `{text}`");
        }
    }
    let e = error_of(&format!("ground_z_m = 0.0\n{VALLEY}"));
    assert!(
        e.contains("field `site`:") && e.contains("expected one"),
        "{e}"
    );
    let e = error_of("ground_profile = [[0.0, 0.0], [40.0, nan]]");
    assert!(
        e.contains("site.ground_profile[1]") && e.contains("finite"),
        "{e}"
    );
}

/// The Wild Bridge with every `[arch_bridge]` element count times `factor` and the deck element
/// length divided by it.
fn refined_wild(factor: i64) -> Bridge {
    let mut doc: toml_edit::DocumentMut = wild_text().parse().unwrap();
    let arch = &mut doc["arch_bridge"];
    for key in ["arch_elements_per_bar", "column_elements", "pier_elements"] {
        let n = arch[key].as_integer().unwrap();
        arch[key] = toml_edit::value(n * factor);
    }
    let l = arch["deck_element_length_m"].as_float().unwrap();
    arch["deck_element_length_m"] = toml_edit::value(l / factor as f64);
    Bridge::from_source(&SourceFile::from_text("wild_x10.toml", doc.to_string()))
        .unwrap_or_else(|e| panic!("{e}"))
}

fn resolution() -> WindResolution {
    WindResolution {
        deck_spacing_m: 5.0,
        structure_spacing_m: Some(DEFAULT_STRUCTURE_SPACING_M),
    }
}

#[test]
fn wind_points_follow_the_spacing_not_the_mesh() {
    let shipped = refined_wild(1);
    let fine = refined_wild(10);
    let n_shipped = shipped
        .wind_points_with(&shipped.ground, resolution())
        .len();
    let n_fine = fine.wind_points_with(&fine.ground, resolution()).len();
    let n_every_node = fine.wind_points(5.0).len();
    println!("wind points: shipped {n_shipped}, 10x mesh {n_fine} (every node: {n_every_node})");
    // The shipped arch's 6.25 m elements cannot hold the 5 m targets: 78 against 109 points.
    assert!(
        n_fine as f64 <= 1.5 * n_shipped as f64,
        "{n_fine} vs {n_shipped}"
    );
    assert!(n_every_node > 4 * n_fine, "{n_every_node} vs {n_fine}");
    // Along every chain, consecutive points at most 5 m plus an element apart (between points:
    // the folded approach piers of issue 10 part 1 dip below the ground, where none can be).
    let points = fine.wind_points_with(&fine.ground, resolution());
    let mut is_point = vec![false; fine.nodes.len()];
    for p in &points {
        if let Some(n) = p.node {
            is_point[n] = true;
        }
    }
    for chain in wvbi::model::wind_points::member_chains(&fine) {
        let stations: Vec<f64> = chain
            .nodes
            .iter()
            .zip(&chain.stations_m)
            .filter(|(n, _)| is_point[**n])
            .map(|(_, s)| *s)
            .collect();
        let element = chain
            .stations_m
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(0.0, f64::max);
        for w in stations.windows(2) {
            let gap = w[1] - w[0];
            assert!(gap <= 5.0 + element + 1e-6, "{:?}: gap {gap}", chain.group);
        }
    }
}

/// Linear interpolation along the chains is exact for a wind linear in space: the coarse points
/// load the nodes as if every node were a point (static force, buffeting), to rounding.
#[test]
fn nodes_between_points_are_loaded_exactly_for_a_linear_wind() {
    let bridge = refined_wild(10);
    let model = model::assemble(&bridge);
    let linear =
        |p: &wvbi::model::wind_points::WindPoint, a: [f64; 3]| a[0] + a[1] * p.x_m + a[2] * p.z_m;
    let force = |points: &[wvbi::model::wind_points::WindPoint]| {
        let speeds = vec![24.0; points.len()];
        let aero = BridgeAero::new(&bridge, &model, points, &speeds, RHO_AIR).unwrap();
        let u: Vec<f64> = points
            .iter()
            .map(|p| linear(p, [0.5, 0.02, -0.03]))
            .collect();
        let w: Vec<f64> = points
            .iter()
            .map(|p| linear(p, [-0.2, 0.01, 0.015]))
            .collect();
        let mut out = vec![0.0; model.dof_count()];
        aero.add_buffeting_force(&u, &w, &mut out);
        (aero.static_force().to_vec(), out)
    };
    let coarse = bridge.wind_points_with(&bridge.ground, resolution());
    let every = bridge.wind_points(5.0);
    assert!(coarse.len() * 4 < every.len());
    let (s_coarse, b_coarse) = force(&coarse);
    let (s_every, b_every) = force(&every);
    let scale = |v: &[f64]| v.iter().map(|x| x.abs()).fold(0.0, f64::max);
    for (a, b) in s_coarse.iter().zip(&s_every) {
        assert!((a - b).abs() <= 1e-12 * scale(&s_every));
    }
    for (a, b) in b_coarse.iter().zip(&b_every) {
        assert!((a - b).abs() <= 1e-11 * scale(&b_every), "{a} vs {b}");
    }
}
