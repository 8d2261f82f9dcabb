//! The operator's year (issue 29) on the real artefact: a small wind management study of the
//! Wild Bridge and its truck (16 coupled runs) with `[year]`, its tables `annual_risk` and
//! `annual_hours` against a hand integral of the study's own fragility tables (the trapezoid
//! rule in u, EN 1991-1-4's c_r(z) for the climate and the anemometer, the plan's lines read
//! from `wind_restrictions`), `wvbi year` from the folder without simulating, invariance when
//! the bridge axis and the sectors rotate together, and bad climate and traffic files named with
//! file, field and value.

use std::path::{Path, PathBuf};
use std::process::Command;

use wvbi::table::{
    AnnualHoursRow, AnnualRiskRow, FragilityRow, OverturningProbabilityRow, WindRestrictionRow,
    read_rows,
};

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

const CROSSINGS_PER_DAY: f64 = 100.0;
/// The climate: 60 % of the time from the south (normal to the deck, towards +y), 40 % from the
/// north (its mirror), 10-minute means at 10 m in terrain II.
const SECTORS: [(f64, f64, f64, f64); 2] = [(180.0, 0.6, 7.0, 2.0), (0.0, 0.4, 5.0, 1.6)];

fn climate(rotation_deg: f64, edit: impl Fn(String) -> String) -> String {
    let sectors: Vec<String> = SECTORS
        .iter()
        .map(|(d, f, a, k)| {
            format!(
                "{{ direction_deg = {:.1}, frequency = {f}, scale_mps = {a}, shape = {k}, sd_scale_mps = 0.3, sd_shape = 0.1 }}",
                (d + rotation_deg) % 360.0
            )
        })
        .collect();
    edit(format!(
        "[climate]\nstatus = \"assumed\"\nsource = \"test\"\nheight_m = 10.0\nterrain = \"II\"\naveraging_time_s = 600.0\nsectors = [{}]\n",
        sectors.join(", ")
    ))
}

fn traffic(class: &str) -> String {
    format!(
        "[traffic]\nstatus = \"assumed\"\nsource = \"test\"\nhourly_profile = [{}]\n[[traffic.classes]]\nclass = \"{class}\"\naadt = {CROSSINGS_PER_DAY}\nsplit = [{{ lane = \"lane1\", direction = \"eastbound\", share = 1.0 }}]\nspeeds = [{{ speed_kmh = 120.0, share = 1.0 }}]\n",
        vec!["0.041666666666666664"; 23].join(", ") + ", 0.041666666666666685"
    )
}

fn year_table(axis_deg: f64) -> String {
    format!(
        "[year]\nclimate = \"climate.toml\"\ntraffic = \"traffic.toml\"\nbridge_axis_azimuth_deg = {axis_deg:.1}\ninterval_draws = 40\n"
    )
}

fn pipeline(dir: &Path) -> String {
    let data = repo().join("data");
    format!(
        r#"name = "year_test"
bridge = "{}"
vehicle = "{}"
seed = 29
[sweep]
basic_wind_speed_mps = [10.0, 20.0, 30.0]
vehicle_speed_kmh = [80.0, 120.0]
seed = [0, 1]
[simulation]
contact = "unilateral"
[analysis]
vertical_f0_hz = 2.62
spectra = false
[analysis.wind_management]
probability = 0.01
speed_limits_kmh = [120.0, 80.0]
limits_from = ["safety"]
[analysis.wind_management.anemometer]
x_m = 78.5
y_m = -6.0
height_above_ground_m = 10.0
statistic = "mean_10min"
[output]
keep_logs = "none"
{}"#,
        data.join("bridges/wild_bridge.toml").display(),
        data.join("vehicles/high_sided_truck.toml").display(),
        year_table(90.0)
    )
    .replace(
        "climate.toml",
        &dir.join("climate.toml").display().to_string(),
    )
    .replace(
        "traffic.toml",
        &dir.join("traffic.toml").display().to_string(),
    )
}

fn wvbi(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_wvbi"))
        .args(args)
        .output()
        .expect("wvbi runs")
}

fn study() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("climate.toml"), climate(0.0, |s| s)).unwrap();
    std::fs::write(dir.path().join("traffic.toml"), traffic("high_sided_truck")).unwrap();
    let file = dir.path().join("pipeline.toml");
    std::fs::write(&file, pipeline(dir.path())).unwrap();
    let out = dir.path().join("out");
    let o = wvbi(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (dir, out)
}

/// The standard normal CDF by the complementary error function (libm).
fn phi(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// P(overturning | U_b = u) at one speed, read by hand from the study's tables: the lognormal
/// fit when it has one, else the observed fractions held up to the next simulated wind and 1
/// above the highest.
fn curve(fragility: &FragilityRow, observed: Vec<(f64, f64)>) -> impl Fn(f64) -> f64 + use<> {
    let fit = (fragility.status == "ok").then(|| {
        (
            fragility.median_basic_wind_speed_mps.unwrap(),
            fragility.log_std.unwrap(),
        )
    });
    move |u: f64| match fit {
        _ if u <= 0.0 => 0.0,
        Some((theta, beta)) => phi((u / theta).ln() / beta),
        None => {
            let mut p = 0.0;
            for &(w, f) in &observed {
                p = f64::max(p, f);
                if u <= w {
                    return p;
                }
            }
            1.0
        }
    }
}

/// The Weibull density of U_b of a climate sector at 10 m in terrain II: U(10 m) = c_r U_b.
fn density(a_mps: f64, k: f64, u: f64) -> f64 {
    let a = a_mps / (0.19 * (10.0f64 / 0.05).ln());
    (k / a) * (u / a).powf(k - 1.0) * (-(u / a).powf(k)).exp()
}

/// The simulated winds, where a curve without a fit jumps: the trapezoid rule is applied on
/// each smooth piece between them.
const SIMULATED_WINDS_MPS: [f64; 3] = [10.0, 20.0, 30.0];

/// The trapezoid rule of f over [lo, hi] (hi capped where the climate has no mass left), on
/// the pieces between the simulated winds; at a jump the piece below takes the value held up
/// to the wind, the piece above the one just past it.
fn trapezoid(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let hi = hi.min(80.0);
    let mut cuts = vec![lo];
    cuts.extend(
        SIMULATED_WINDS_MPS
            .iter()
            .copied()
            .filter(|w| *w > lo && *w < hi),
    );
    cuts.push(hi);
    let mut total = 0.0;
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        let n = 20_000;
        let h = (b - a) / n as f64;
        let (fa, fb) = (f(a + 1e-12 * b), f(b));
        let mut s = 0.5 * (fa + fb);
        for i in 1..n {
            s += f(a + i as f64 * h);
        }
        total += s * h;
    }
    total
}

#[test]
fn the_year_of_a_small_study_is_the_hand_integral_of_its_tables() {
    let (dir, out) = study();
    let tables = out.join("tables");
    let fragility: Vec<FragilityRow> = read_rows(&tables.join("fragility.parquet")).unwrap();
    let observed: Vec<OverturningProbabilityRow> =
        read_rows(&tables.join("overturning_probability.parquet")).unwrap();
    let lines: Vec<WindRestrictionRow> =
        read_rows(&tables.join("wind_restrictions.parquet")).unwrap();
    let risk: Vec<AnnualRiskRow> = read_rows(&tables.join("annual_risk.parquet")).unwrap();
    let hours: Vec<AnnualHoursRow> = read_rows(&tables.join("annual_hours.parquet")).unwrap();
    let at_speed = |v: f64| {
        let f = fragility
            .iter()
            .find(|f| f.criterion == "stated" && f.vehicle_speed_kmh == v)
            .unwrap();
        let mut o: Vec<(f64, f64)> = observed
            .iter()
            .filter(|o| o.criterion == "stated" && o.vehicle_speed_kmh == v)
            .filter(|o| o.basic_wind_speed_mps > 0.0)
            .map(|o| (o.basic_wind_speed_mps, o.fraction))
            .collect();
        o.sort_by(|a, b| a.0.total_cmp(&b.0));
        curve(f, o)
    };
    let (p120, p80) = (at_speed(120.0), at_speed(80.0));
    // The plan's lines in U_b: the anemometer's 10-minute mean at 10 m is c_r(10) U_b.
    let c_r = 0.19 * (10.0f64 / 0.05).ln();
    let mut edges: Vec<(f64, Option<f64>)> = lines
        .iter()
        .filter(|l| l.bound != "none" && l.classes.contains("high_sided_truck"))
        .map(|l| (l.from_wind_mps.unwrap() / c_r, l.max_speed_kmh))
        .collect();
    edges.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(
        !edges.is_empty(),
        "the study's plan restricts the truck: {lines:?}"
    );
    let crossings = 365.0 * CROSSINGS_PER_DAY;
    let (mut free, mut held) = (0.0, 0.0);
    for &(_, f, a, k) in &SECTORS {
        let p = |curve: &dyn Fn(f64) -> f64, lo: f64, hi: f64| {
            trapezoid(|u| curve(u) * density(a, k, u), lo, hi)
        };
        free += f * p(&p120, 0.0, 80.0);
        held += f * p(&p120, 0.0, edges[0].0);
        for (i, &(lo, limit)) in edges.iter().enumerate() {
            let hi = edges.get(i + 1).map_or(80.0, |e| e.0);
            held += f * match limit {
                Some(v) if v < 120.0 => p(&p80, lo, hi),
                Some(_) => p(&p120, lo, hi),
                None => 0.0,
            };
        }
    }
    let year = risk.iter().find(|r| r.band == "year").unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-5 * b.abs().max(1e-12);
    assert!(
        close(year.overturnings_unrestricted_per_year, crossings * free),
        "{} vs hand {}",
        year.overturnings_unrestricted_per_year,
        crossings * free
    );
    assert!(
        close(year.overturnings_restricted_per_year, crossings * held),
        "{} vs hand {}",
        year.overturnings_restricted_per_year,
        crossings * held
    );
    assert!(year.overturnings_restricted_per_year < year.overturnings_unrestricted_per_year);
    for r in &risk {
        assert!(r.overturnings_unrestricted_lower <= r.overturnings_unrestricted_per_year);
        assert!(r.overturnings_unrestricted_per_year <= r.overturnings_unrestricted_upper);
    }
    // Hours: H(u) = 8760 sum_s f_s exp(-(c_r u / A_s)^k_s), per line and per threshold.
    let h = |u: f64| {
        8760.0
            * SECTORS
                .iter()
                .map(|(_, f, a, k)| f * (-(c_r * u / a).powf(*k)).exp())
                .sum::<f64>()
    };
    for r in risk.iter().filter(|r| r.band == "line") {
        let hand = h(r.from_basic_wind_speed_mps) - r.to_basic_wind_speed_mps.map_or(0.0, h);
        assert!(
            close(r.hours_per_year, hand),
            "{} vs {hand}",
            r.hours_per_year
        );
        assert!((r.from_basic_wind_speed_mps * c_r - r.from_wind_mps.unwrap()).abs() < 1e-9);
    }
    for r in &hours {
        assert!(close(r.hours_above_per_year, h(r.wind_mps / c_r)));
    }
    // The north wind's mirrored lane (lane2) was not simulated: said in the note.
    assert!(year.note.as_deref().unwrap_or("").contains("mirrored lane"));
    // The report has the page.
    assert!(out.join("report/year.html").exists());
    // Every reader a dashboard uses opens the year's tables with the documented types.
    let mut c = Command::new("python3");
    c.arg(repo().join("tests/python/check_tables.py"))
        .arg(&tables)
        .arg(repo().join("schemas/tables"))
        .args([
            "--optional",
            &format!(
                "{},{},{},identified_modes,stabilization,setup_modes",
                wvbi::table::DESIGN_TABLES.join(","),
                wvbi::table::SEARCH_TABLES.join(","),
                wvbi::table::LADDER_TABLES.join(",")
            ),
        ]);
    if std::env::var_os("CI").is_some() {
        c.arg("--require-all");
    }
    let o = c.output().unwrap();
    assert!(
        o.status.success(),
        "check_tables.py:\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );

    // From the folder, without simulating: the same tables.
    let again = dir.path().join("again");
    let o = wvbi(&[
        "year",
        out.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let risk2: Vec<AnnualRiskRow> = read_rows(&again.join("annual_risk.parquet")).unwrap();
    assert_eq!(risk2, risk);

    // The bridge axis and the sectors rotated together: the same year.
    let rot = dir.path().join("rotated");
    std::fs::create_dir_all(&rot).unwrap();
    std::fs::write(rot.join("climate.toml"), climate(40.0, |s| s)).unwrap();
    std::fs::write(rot.join("traffic.toml"), traffic("high_sided_truck")).unwrap();
    std::fs::write(rot.join("year.toml"), year_table(130.0)).unwrap();
    let rot_out = rot.join("out");
    let o = wvbi(&[
        "year",
        out.to_str().unwrap(),
        "--settings",
        rot.join("year.toml").to_str().unwrap(),
        "--out",
        rot_out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rotated: Vec<AnnualRiskRow> = read_rows(&rot_out.join("annual_risk.parquet")).unwrap();
    assert_eq!(rotated, risk);

    // Bad files: each error names the file, the field and the value.
    let cases: [(&str, String, String, &[&str]); 5] = [
        (
            "sum",
            climate(0.0, |s| s.replace("frequency = 0.4", "frequency = 0.3")),
            traffic("high_sided_truck"),
            &["climate.toml", "climate.sectors", "sum to 0.9"],
        ),
        (
            "shape",
            climate(0.0, |s| s.replace("shape = 2", "shape = -2")),
            traffic("high_sided_truck"),
            &["climate.toml", "climate.sectors[0].shape", "-2"],
        ),
        (
            "height",
            climate(0.0, |s| s.replace("height_m = 10.0\n", "")),
            traffic("high_sided_truck"),
            &["climate.toml", "climate.height_m", "missing"],
        ),
        (
            "averaging",
            climate(0.0, |s| s.replace("averaging_time_s = 600.0\n", "")),
            traffic("high_sided_truck"),
            &["climate.toml", "climate.averaging_time_s", "missing"],
        ),
        (
            "class",
            climate(0.0, |s| s),
            traffic("bus"),
            &["traffic.toml", "traffic.classes[0].class", "\"bus\""],
        ),
    ];
    for (name, c, t, expected) in cases {
        let bad = dir.path().join(format!("bad_{name}"));
        std::fs::create_dir_all(&bad).unwrap();
        std::fs::write(bad.join("climate.toml"), c).unwrap();
        std::fs::write(bad.join("traffic.toml"), t).unwrap();
        std::fs::write(bad.join("year.toml"), year_table(90.0)).unwrap();
        let o = wvbi(&[
            "year",
            out.to_str().unwrap(),
            "--settings",
            bad.join("year.toml").to_str().unwrap(),
            "--out",
            bad.join("out").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{name}: accepted");
        for e in expected {
            assert!(err.contains(e), "{name}: `{e}` not in: {err}");
        }
    }
}
