//! End-to-end tests of the `oobleck-viscosity` binary on synthetic run directories.
//!
//! Each test writes a `series.parquet` (the columns of `oobleck-shear`) and a
//! `final.h5` into a temporary directory, runs the binary and checks the printed
//! and written means and errors against values computed here, independently of
//! the library: the mean of the rows after the transient, and for uncorrelated
//! noise the standard error `s / sqrt(n)` (the blocking plateau of white noise).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use oobleck_formats::schema::{RunRow, SeriesColumn, SeriesRow};
use oobleck_formats::{read_table, write_packing, Provenance, TableWriter, UnitSystem, Value};
use oobleck_geometry::particles::Particles;
use oobleck_geometry::SimBox;
use oobleck_geometry::Vec3;

const BIN: &str = env!("CARGO_BIN_EXE_oobleck-viscosity");

/// Rows of the synthetic series.
const ROWS: usize = 400;
/// Strain between rows.
const INTERVAL: f64 = 0.05;
/// Rows dropped by the default rule: max(strain 1 = 20 rows, 20 % = 80 rows).
const DEFAULT_FIRST: usize = 80;
/// Rows carrying a start-up overshoot (inside the default transient, longer than strain 1).
const OVERSHOOT_ROWS: usize = 60;
/// Size of the overshoot added to every stress column, eta0 gamma_dot.
const OVERSHOOT: f64 = 50.0;
/// Standard deviation of the noise of eta_r.
const NOISE: f64 = 1.0;
/// Box edge (a) and particle count of final.h5.
const EDGE: f64 = 10.0;

/// Deterministic standard normal deviates (splitmix64 + Box-Muller), no library involved.
struct Gauss(u64);
impl Gauss {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// A synthetic run: its directory and the eta_r column written.
struct Run {
    dir: PathBuf,
    eta_r: Vec<f64>,
}

/// Write a run directory: every float column is `base + noise` (base = column
/// index), plus the overshoot on the first rows; `z` is constant. `drop` removes
/// a column, `scene` is the parameters text of the provenance. Rate units.
fn write_run(dir: &Path, seed: u64, scene: &str, drop: Option<SeriesColumn>) -> Run {
    write_run_in(dir, seed, scene, drop, UnitSystem::Rate)
}

/// [`write_run`] in the unit system `units`.
fn write_run_in(dir: &Path, seed: u64, scene: &str, drop: Option<SeriesColumn>, units: UnitSystem) -> Run {
    std::fs::create_dir_all(dir).unwrap();
    let columns: Vec<SeriesColumn> = SeriesRow::columns().into_iter().filter(|c| Some(*c) != drop).collect();
    let prov = Provenance::new("oobleck-shear", "0.1.0", scene);
    let schema = columns.iter().map(|&c| SeriesRow::column(c, units)).collect();
    let mut w = TableWriter::create(&dir.join("series.parquet"), schema, &prov, Some(units)).unwrap();
    let mut g = Gauss(seed);
    let mut eta_r = Vec::new();
    for i in 0..ROWS {
        let strain = INTERVAL * (i + 1) as f64;
        let over = if i < OVERSHOOT_ROWS { OVERSHOOT } else { 0.0 };
        let row: Vec<Value> = columns
            .iter()
            .enumerate()
            .map(|(k, &c)| match c {
                SeriesColumn::Strain | SeriesColumn::Time => Value::F64(strain),
                SeriesColumn::ShearRate => Value::F64(1.0),
                SeriesColumn::Z => Value::F64(4.5),
                SeriesColumn::Steps | SeriesColumn::Rebuilds => Value::I64(i as i64),
                _ => {
                    let v = k as f64 + over + NOISE * g.next();
                    if c == SeriesColumn::ETA_R {
                        eta_r.push(v);
                    }
                    Value::F64(v)
                }
            })
            .collect();
        w.push_row(&row).unwrap();
    }
    w.finish().unwrap();
    let simbox = SimBox::new_3d(EDGE, EDGE, EDGE);
    let particles =
        Particles { position: vec![Vec3::new(2.0, 2.0, 2.0), Vec3::new(6.0, 6.0, 6.0)], radius: vec![1.0, 1.0], species: vec![0, 0] };
    write_packing(&dir.join("final.h5"), &simbox, &particles, &[], &prov).unwrap();
    Run { dir: dir.to_path_buf(), eta_r }
}

fn run_bin(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(BIN).args(args).output().expect("the binary runs")
}

fn mean_and_naive_error(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let s2 = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (s2 / n).sqrt())
}

/// Flyvbjerg-Petersen blocking written out independently of the library: halve
/// until fewer than 2 blocks, and take the first level with at least 4 blocks and
/// `B^3 > 2 n (sigma_B / sigma_1)^4` (the documented plateau rule).
/// Returns (stderr, number of blocks at that level).
fn blocking_reference(x: &[f64]) -> (f64, usize) {
    let n = x.len();
    let sigma = |b: &[f64]| {
        let m = b.iter().sum::<f64>() / b.len() as f64;
        (b.iter().map(|v| (v - m).powi(2)).sum::<f64>() / b.len() as f64 / (b.len() - 1) as f64).sqrt()
    };
    let sigma0 = sigma(x);
    let mut blocks = x.to_vec();
    let mut len = 1usize;
    while blocks.len() >= 4 {
        let s = sigma(&blocks);
        if (len as f64).powi(3) > 2.0 * n as f64 * (s / sigma0).powi(4) {
            return (s, blocks.len());
        }
        blocks = blocks.chunks_exact(2).map(|p| (p[0] + p[1]) / 2.0).collect();
        len *= 2;
    }
    panic!("no plateau for white noise");
}

/// The (mean, error) printed on the line of `name`.
fn printed(stdout: &str, name: &str) -> (f64, f64) {
    let line = stdout.lines().find(|l| l.split_whitespace().next() == Some(name)).expect("quantity line");
    let f: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(f[2], "+-", "{line}");
    (f[1].parse().unwrap(), f[3].parse().unwrap())
}

#[test]
fn single_run_mean_and_error_match_independent_values() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_run(&tmp.path().join("run"), 42, "[flow]\nshear_rate = 1.0\n", None);
    let csv = tmp.path().join("out.csv");
    let out = run_bin(&[run.dir.as_os_str(), "--csv".as_ref(), csv.as_os_str()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));

    let (mean, naive) = mean_and_naive_error(&run.eta_r[DEFAULT_FIRST..]);
    // with the overshoot rows included (strain-1 rule only) the mean would be off by ~4
    let (pm, pe) = printed(&stdout, "eta_r");
    assert!((pm - mean).abs() < 1e-5 * mean.abs(), "printed mean {pm} vs {mean}");
    let (reference, n_blocks) = blocking_reference(&run.eta_r[DEFAULT_FIRST..]);
    assert!((pe / reference - 1.0).abs() < 1e-3, "printed error {pe} vs blocking reference {reference}");
    // white noise: the plateau estimates s/sqrt(n), within 3 of its own relative
    // uncertainty 1/sqrt(2 (n_blocks - 1)) (Flyvbjerg & Petersen eq. 28)
    let tolerance = 3.0 / (2.0 * (n_blocks - 1) as f64).sqrt();
    assert!((pe / naive - 1.0).abs() < tolerance, "printed error {pe} vs s/sqrt(n) {naive} (tolerance {tolerance})");
    assert!(stdout.contains(&format!("{} of {ROWS} rows", ROWS - DEFAULT_FIRST)), "{stdout}");
    assert!(stdout.contains("eta0"));

    let t = read_table(&run.dir.join("viscosity.parquet")).unwrap();
    assert_eq!(t.len(), 1);
    let wm = t.f64("eta_r").unwrap()[0];
    let we = t.f64("eta_r_err").unwrap()[0];
    assert!((wm - mean).abs() < 1e-12 * mean.abs(), "written mean {wm} vs {mean}");
    assert!((we - pe).abs() < 1e-3 * pe, "written error {we} vs printed {pe}");
    assert_eq!(t.unit("eta_r"), Some("eta0"));
    assert_eq!(t.f64("z_err").unwrap()[0], 0.0);
    let phi = 2.0 * 4.0 / 3.0 * std::f64::consts::PI / EDGE.powi(3);
    assert!((t.f64("phi").unwrap()[0] - phi).abs() < 1e-12);
    assert!((t.f64("strain_from").unwrap()[0] - INTERVAL * DEFAULT_FIRST as f64).abs() < 1e-9);
    assert_eq!(t.utf8("varying").unwrap()[0], "");
    let prov = t.provenance().unwrap();
    assert_eq!(prov.tool, "oobleck-viscosity");
    assert!(prov.inputs.iter().any(|(p, _)| p.ends_with("series.parquet")));
    let header = std::fs::read_to_string(&csv).unwrap();
    assert!(header.lines().next().unwrap().contains("eta_r_err"));
}

#[test]
fn skip_strain_overrides_the_default_rule() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_run(&tmp.path().join("run"), 7, "a = 1\n", None);
    let out_file = tmp.path().join("v.parquet");
    // skip strain 5 = 100 rows
    let out = run_bin(&[run.dir.as_os_str(), "--skip-strain".as_ref(), "5".as_ref(), "-o".as_ref(), out_file.as_os_str()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (mean, _) = mean_and_naive_error(&run.eta_r[100..]);
    let t = read_table(&out_file).unwrap();
    assert!((t.f64("eta_r").unwrap()[0] - mean).abs() < 1e-12 * mean.abs());
    assert_eq!(t.i64("rows_used").unwrap()[0], (ROWS - 100) as i64);
}

#[test]
fn collect_writes_one_row_per_run_and_the_varying_parameters() {
    let tmp = tempfile::tempdir().unwrap();
    let a = write_run(&tmp.path().join("a"), 1, "seed = 3\n[flow]\nshear_rate = 1.0\n[contact]\nkn = 1e4\n", None);
    let b = write_run(&tmp.path().join("b"), 2, "seed = 3\n[contact]\nkn = 1e4\n[flow]\nshear_rate = 0.1\n", None);
    let out_file = tmp.path().join("flow.parquet");
    let out = run_bin(&["--collect".as_ref(), a.dir.as_os_str(), b.dir.as_os_str(), "-o".as_ref(), out_file.as_os_str()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let t = read_table(&out_file).unwrap();
    assert_eq!(t.len(), 2);
    assert_eq!(t.utf8("varying").unwrap(), &["flow.shear_rate=1.0".to_string(), "flow.shear_rate=0.1".to_string()]);
    for (i, r) in [&a, &b].iter().enumerate() {
        let (mean, _) = mean_and_naive_error(&r.eta_r[DEFAULT_FIRST..]);
        assert!((t.f64("eta_r").unwrap()[i] - mean).abs() < 1e-12 * mean.abs());
        assert!(t.utf8("run").unwrap()[i].ends_with(r.dir.file_name().unwrap().to_str().unwrap()));
    }
    assert_eq!(t.provenance().unwrap().inputs.len(), 4);
    assert_eq!(t.meta("oobleck.units"), Some("rate"));
    // the synthetic runs' provenance names no packing: the nominal phi is unknown
    assert!(t.f64("phi_nominal").unwrap().iter().all(|x| x.is_nan()));
}

/// One flow curve holds runs of one unit system: runs in two systems are refused with
/// the runs of each named, and no table is written; runs in one other system give a table
/// in that system's units.
#[test]
fn collect_refuses_runs_of_different_unit_systems() {
    let tmp = tempfile::tempdir().unwrap();
    let a = write_run_in(&tmp.path().join("rate-a"), 1, "a = 1\n", None, UnitSystem::Rate);
    let b = write_run_in(&tmp.path().join("repulsion-b"), 2, "a = 2\n", None, UnitSystem::Repulsion);
    let c = write_run_in(&tmp.path().join("repulsion-c"), 3, "a = 3\n", None, UnitSystem::Repulsion);
    let out_file = tmp.path().join("flow.parquet");
    let collect = |runs: &[&Run]| {
        let mut v: Vec<&std::ffi::OsStr> = vec!["--collect".as_ref()];
        v.extend(runs.iter().map(|r| r.dir.as_os_str()));
        v.extend(["-o".as_ref(), out_file.as_os_str()]);
        run_bin(&v)
    };
    let err = failure(&collect(&[&a, &b, &c]));
    let names = format!("rate: {}; repulsion: {}, {}", a.dir.display(), b.dir.display(), c.dir.display());
    assert!(err.contains("different unit systems") && err.contains(&names), "{err}");
    assert!(!out_file.exists());
    let out = collect(&[&b, &c]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let t = read_table(&out_file).unwrap();
    let u = UnitSystem::Repulsion;
    assert_eq!(t.meta("oobleck.units"), Some(u.key()));
    assert_eq!(t.meta("oobleck.unit_system"), Some(u.describe().as_str()));
    assert_eq!(t.unit("shear_rate"), Some(u.rate_unit()));
    assert_eq!(t.unit("n1_err"), Some(u.stress_unit()));
    assert_eq!(t.unit("eta_r"), Some("eta0"));
}

fn failure(out: &Output) -> String {
    assert!(!out.status.success(), "expected failure, got {}", String::from_utf8_lossy(&out.stdout));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn missing_directory_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("no_such_run");
    let err = failure(&run_bin(&[missing.as_os_str()]));
    assert!(err.contains("no_such_run") && err.contains("not a run directory"), "{err}");
}

#[test]
fn missing_column_names_the_file_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_run(&tmp.path().join("run"), 3, "a = 1\n", Some(SeriesColumn::N2(Some(2))));
    let err = failure(&run_bin(&[run.dir.as_os_str()]));
    assert!(err.contains("series.parquet") && err.contains("column n2_dashpot"), "{err}");
    assert!(!run.dir.join("viscosity.parquet").exists());
}

#[test]
fn missing_final_packing_names_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_run(&tmp.path().join("run"), 4, "a = 1\n", None);
    std::fs::remove_file(run.dir.join("final.h5")).unwrap();
    let err = failure(&run_bin(&[run.dir.as_os_str()]));
    assert!(err.contains("final.h5"), "{err}");
}

#[test]
fn too_short_series_and_several_runs_without_collect_fail() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_run(&tmp.path().join("run"), 5, "a = 1\n", None);
    // strain 19.8 leaves 4 rows, fewer than the minimum
    let err = failure(&run_bin(&[run.dir.as_os_str(), "--skip-strain".as_ref(), "19.8".as_ref()]));
    assert!(err.contains("series.parquet") && err.contains("rows remain"), "{err}");
    let err = failure(&run_bin(&[run.dir.as_os_str(), run.dir.as_os_str()]));
    assert!(err.contains("--collect"), "{err}");
}
