//! Skewed mean winds (`wind.direction_deg`, issue 13 part 3): the default is byte for byte
//! today's, the bridge's static load follows the cosine rule, the field's coherence sees the
//! separations projected along and across the wind, bad directions are errors.

use std::path::Path;

use wvbi::config::SourceFile;
use wvbi::excitation::Component;
use wvbi::excitation::wind_config::WindConfig;
use wvbi::pipeline::{Override, Pipeline};
use wvbi::simulate::prepare::RunModel;
use wvbi::simulate::{EmbeddedFile, RunConfig, WindSettings, simulate_run};

fn embedded(path: &str) -> EmbeddedFile {
    EmbeddedFile {
        file: path.into(),
        text: std::fs::read_to_string(path).unwrap(),
    }
}

fn config(wind: WindSettings) -> RunConfig {
    RunConfig {
        seed: 5,
        basic_wind_speed_mps: 20.0,
        vehicle_speed_kmh: 120.0,
        parameters: Default::default(),
        bridge: embedded("data/bridges/wild_bridge.toml"),
        vehicle: embedded("data/vehicles/high_sided_truck.toml"),
        wind,
        road: Default::default(),
        simulation: Default::default(),
    }
}

#[test]
fn at_ninety_degrees_the_run_is_todays_byte_for_byte() {
    // A run the truck completes (at 20 m/s and 120 km/h it stays up on the shipped bridge but
    // not on the family-8 candidate of benches/families, where it rolls past its tip angle by
    // 0.05 degrees): this test is about the default direction, not about the wind.
    let default = RunConfig {
        basic_wind_speed_mps: 15.0,
        ..config(WindSettings::default())
    };
    // The same run with `direction_deg = 90` written out, read back as a run.toml.
    let text = default
        .to_toml()
        .replacen("[wind]\n", "[wind]\ndirection_deg = 90.0\n", 1);
    assert!(text.contains("direction_deg = 90.0"));
    let explicit = RunConfig::from_source(&SourceFile::from_text("run.toml", text)).unwrap();
    assert_eq!(explicit.to_toml(), default.to_toml());
    assert_eq!(explicit.run_id(), default.run_id());
    assert!(!default.to_toml().contains("direction_deg"));
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.mcap"), dir.path().join("b.mcap"));
    simulate_run(&default, &a).unwrap();
    simulate_run(&explicit, &b).unwrap();
    assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap());
}

#[test]
fn the_static_bridge_load_follows_the_cosine_rule() {
    // F_s is q = rho U_n^2 / 2 times the coefficients in every entry (drag, lift, moment), so
    // with U_n = U sin(theta) every entry is sin^2(theta) times the normal wind's.
    let steady = |deg: f64| WindSettings {
        turbulent: false,
        direction_deg: deg,
        ..WindSettings::default()
    };
    let normal = RunModel::new(&config(steady(90.0))).unwrap();
    let f90 = normal.wind.as_ref().unwrap().aero.static_force().to_vec();
    let scale = f90.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(scale > 0.0);
    for deg in [60.0, 30.0, 135.0, 0.0] {
        let skew = RunModel::new(&config(steady(deg))).unwrap();
        let f = skew.wind.as_ref().unwrap().aero.static_force();
        let s2 = f64::to_radians(deg).sin().powi(2);
        for (i, (a, b)) in f.iter().zip(&f90).enumerate() {
            assert!(
                (a - s2 * b).abs() <= 1e-12 * scale,
                "{deg} deg, entry {i}: {a} vs sin^2 x {b}"
            );
        }
    }
}

#[test]
fn the_transfer_matrix_has_the_coherence_of_the_projected_separations() {
    let text = std::fs::read_to_string("data/wind/example.toml").unwrap();
    let mut c = WindConfig::from_source(&SourceFile::from_text("example.toml", text)).unwrap();
    let theta = 35f64.to_radians();
    let (ex, ey) = (theta.cos(), theta.sin());
    c.spec.coherence.mean_wind_axis = Some([ex, ey]);
    let spec = &c.spec;
    let n = spec.point_count();
    let decay = wvbi::excitation::Davenport::default().decay;
    for (component, m) in [(Component::U, 3), (Component::V, 40), (Component::W, 200)] {
        let (h, _) = spec.transfer_matrix(component, m).unwrap();
        let f = spec.grid.freq_hz(m);
        let df = spec.grid.freq_step_hz();
        let at = |j: usize, k: usize| h[j * (j + 1) / 2 + k];
        for j in 0..n {
            for k in 0..=j {
                let hh: f64 = (0..=k).map(|i| at(j, i) * at(k, i)).sum();
                let (a, b) = (spec.points_m[j], spec.points_m[k]);
                let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                // Along and across the wind by hand, then Davenport.
                let along = d[0] * ex + d[1] * ey;
                let across = -d[0] * ey + d[1] * ex;
                let [ca, cc, cz] = decay[component.index()];
                let dist =
                    ((ca * along).powi(2) + (cc * across).powi(2) + (cz * d[2]).powi(2)).sqrt();
                let um = 0.5 * (spec.mean_speed_mps[j] + spec.mean_speed_mps[k]);
                let coh = (-f * dist / um).exp();
                let s = (spec.psd(component, j, f) * spec.psd(component, k, f)).sqrt() * df / 2.0;
                let want = s * coh;
                assert!(
                    (hh - want).abs() <= 1e-12 * s,
                    "{component:?} m={m} ({j},{k}): {hh} vs {want}"
                );
            }
        }
    }
}

#[test]
fn a_direction_outside_the_range_is_an_error_naming_field_and_value() {
    for (value, expect) in [
        ("400", "[0, 360)"),
        ("360", "[0, 360)"),
        ("-1", "[0, 360)"),
        ("nan", "[0, 360)"),
        ("270", "not modelled"),
    ] {
        let o = Override::parse(&format!("wind.direction_deg={value}")).unwrap();
        let e = Pipeline::read(Path::new("pipelines/quick.toml"), &[o]).unwrap_err();
        let e = wvbi::error_text(&e);
        assert!(
            e.contains("direction_deg") && e.contains(value) && e.contains(expect),
            "{value}: {e}"
        );
    }
    // In a sweep, each value is checked.
    let o = Override::parse("sweep.\"wind.direction_deg\"=[90.0, 361.0]").unwrap();
    let e = wvbi::error_text(&Pipeline::read(Path::new("pipelines/quick.toml"), &[o]).unwrap_err());
    assert!(e.contains("direction_deg") && e.contains("361"), "{e}");
}
