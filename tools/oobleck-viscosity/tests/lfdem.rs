//! End-to-end tests of `oobleck-viscosity RUN --against-lfdem DATA`: exit statuses and
//! the printed, markdown and CSV tables.
//!
//! The run directories are synthetic: their `series.parquet` (the columns of
//! `oobleck-shear`) is written here from the rows of the LF-DEM reference series in
//! `data/reference/lfdem/`, read by a parser of this file (not the library's), with
//! oobleck's conventions (viscosity parts without the solvent's 1, stresses not divided
//! by the shear rate). Compared with that same series, every difference is zero and the
//! LF-DEM column must show the README's published means and 5-block standard errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use oobleck_formats::schema::{series_columns, SeriesRow, Split};
use oobleck_formats::{Provenance, TableWriter, UnitSystem};

const BIN: &str = env!("CARGO_BIN_EXE_oobleck-viscosity");

/// Shear rate of the synthetic oobleck runs, gamma_dot (not 1, to exercise the division).
const RATE: f64 = 2.0;

fn reference(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/reference/lfdem").join(name)
}

/// The numeric rows of an LF-DEM data file (`#` lines and blank lines skipped).
fn lfdem_rows(file: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(file)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
        .collect()
}

/// Write RUN/series.parquet from LF-DEM rows (1-based columns as in its README), with
/// `shift` added to eta_r.
fn write_run(dir: &Path, rows: &[Vec<f64>], shift: f64) {
    std::fs::create_dir_all(dir).unwrap();
    let columns = series_columns(UnitSystem::Rate);
    let prov = Provenance::new("oobleck-shear", "0.1.0", "[contact]\nmodel = \"lfdem\"\n");
    let mut w = TableWriter::create(&dir.join("series.parquet"), columns, &prov, Some(UnitSystem::Rate)).unwrap();
    for (i, r) in rows.iter().enumerate() {
        let c = |k: usize| r[k - 1];
        let mut row = SeriesRow {
            strain: c(2),
            shear_rate: RATE,
            z: c(18),
            // 0.5 CPU s and 100 steps per row of 0.01 strain
            cpu_s: 0.5 * (i + 1) as f64,
            steps: 100 * (i as i64 + 1),
            ..Default::default()
        };
        // eta_r, eta_hydro, eta_contact, eta_dashpot (STRESS_PARTS order)
        row.eta = Split { total: c(4) + shift, parts: [c(7) - 1.0, 0.0, c(5), c(6), 0.0, 0.0] };
        row.n1.total = c(10) * RATE;
        row.n2.total = c(11) * RATE;
        row.pressure.total = c(12) * RATE;
        row.pressure.parts[1] = c(13) * RATE; // pressure_contact (NORMAL_STRESS_PARTS order)
        let row = row.values();
        w.push_row(&row).unwrap();
    }
    w.finish().unwrap();
}

fn run_bin(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(BIN).args(args).output().expect("the binary runs")
}

fn text(out: &Output) -> (String, String) {
    (String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// The printed table line of a quantity (its label starts the line).
fn line<'a>(stdout: &'a str, label: &str) -> &'a str {
    stdout.lines().find(|l| l.starts_with(label)).unwrap_or_else(|| panic!("no line {label} in\n{stdout}"))
}

#[test]
fn a_run_equal_to_the_frictionless_reference_agrees_and_shows_the_readme_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let data = reference("data_phi055_frictionless.dat");
    let run = tmp.path().join("run");
    write_run(&run, &lfdem_rows(&data), 0.0);
    let (md, csv) = (tmp.path().join("check.md"), tmp.path().join("check.csv"));
    let out = run_bin(&[
        run.as_os_str(),
        "--against-lfdem".as_ref(),
        data.as_os_str(),
        "--from".as_ref(),
        "1".as_ref(),
        "--to".as_ref(),
        "3".as_ref(),
        "--markdown".as_ref(),
        md.as_os_str(),
        "--csv".as_ref(),
        csv.as_os_str(),
        "--lfdem-cpu-per-strain".as_ref(),
        "475".as_ref(),
    ]);
    let (stdout, stderr) = text(&out);
    println!("{stdout}");
    assert_eq!(out.status.code(), Some(0), "{stdout}\n{stderr}");
    // the README's summary (strain 1-3, 5 blocks), both sides, difference zero
    for (label, figure) in [
        ("eta_r (eta0)", "24.458 +- 0.723"),
        ("contact part (eta0)", "17.400 +- 0.734"),
        ("hydro part incl. solvent (eta0)", "6.718 +- 0.075"),
        ("N1/gamma_dot (eta0)", "-4.073 +- 0.341"),
        ("N2/gamma_dot (eta0)", "-4.905 +- 0.751"),
        ("pressure/gamma_dot (eta0)", "25.979 +- 1.174"),
        ("Z (contacts per particle)", "2.823 +- 0.024"),
    ] {
        let l = line(&stdout, label);
        assert_eq!(l.matches(figure).count(), 2, "{l}");
        assert!(l.contains("| 0.00") && l.trim_end().ends_with("yes"), "{l}");
    }
    assert!(stdout.contains("200 oobleck rows, 200 LF-DEM rows"), "{stdout}");
    // 0.5 CPU s per 0.01 strain; the README's mean dt 2.980e-4: about 3356 steps per strain
    assert!(stdout.contains("oobleck 50 CPU s per unit strain, 10000 steps per unit strain"), "{stdout}");
    assert!(stdout.contains("LF-DEM 475 CPU s per unit strain, 3356 steps per unit strain"), "{stdout}");
    assert!(stdout.contains("all 9 quantities within 2 combined SE"), "{stdout}");

    let md = std::fs::read_to_string(&md).unwrap();
    assert!(md.starts_with("# oobleck against LF-DEM (LF_DEM version 00fa7cc0)"), "{md}");
    assert!(md.contains("| quantity | oobleck mean +- SE | LF-DEM mean +- SE |"), "{md}");
    assert!(md.contains("| eta_r (eta0) | 24.458 ± 0.723 | 24.458 ± 0.723 |"), "{md}");
    assert_eq!(md.lines().filter(|l| l.starts_with("| ") && l.ends_with("| yes |")).count(), 9, "{md}");
    let csv = std::fs::read_to_string(&csv).unwrap();
    assert!(csv.starts_with("quantity,unit,oobleck_mean,oobleck_se"), "{csv}");
    assert_eq!(csv.lines().count(), 10);
    assert!(csv.lines().all(|l| l.starts_with("quantity") || l.ends_with(",true")), "{csv}");
}

#[test]
fn a_run_shifted_by_three_combined_se_exits_3_and_names_the_quantity() {
    let tmp = tempfile::tempdir().unwrap();
    let data = reference("data_phi052_mu1.dat");
    let run = tmp.path().join("run");
    // the README's frictional eta_r error 3.175 on both sides: combined sqrt(2) * 3.175
    let shift = 3.0 * 2f64.sqrt() * 3.175;
    write_run(&run, &lfdem_rows(&data), shift);
    let md = tmp.path().join("docs/check.md");
    std::fs::create_dir_all(md.parent().unwrap()).unwrap();
    let args = |from: &str, to: &str| -> Vec<std::ffi::OsString> {
        vec![
            run.clone().into(),
            "--against-lfdem".into(),
            data.clone().into(),
            "--from".into(),
            from.into(),
            "--to".into(),
            to.into(),
            "--markdown".into(),
            md.clone().into(),
        ]
    };
    let a = args("1", "2");
    let out = run_bin(&a.iter().map(|s| s.as_os_str()).collect::<Vec<_>>());
    let (stdout, stderr) = text(&out);
    println!("{stdout}");
    assert_eq!(out.status.code(), Some(3), "{stdout}\n{stderr}");
    let l = line(&stdout, "eta_r (eta0)");
    assert!(l.contains("127.533 +- 3.175") && l.contains("| 3.00") && l.trim_end().ends_with("NO"), "{l}");
    assert!(line(&stdout, "contact part").trim_end().ends_with("yes"));
    assert!(stdout.contains("1 of 9 quantities outside 2 combined SE: eta_r"), "{stdout}");
    // the table is written even when the comparison fails
    assert!(std::fs::read_to_string(&md).unwrap().contains("| NO |"));

    // the same run over a window it does not reach is bad input (2), naming the file
    let a = args("1", "2.5");
    let out = run_bin(&a.iter().map(|s| s.as_os_str()).collect::<Vec<_>>());
    let (_, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("series.parquet") && stderr.contains("ends at strain 2"), "{stderr}");
}

/// Three realizations: the reference series shifted by +s, 0 and -s in eta_r, s three
/// combined SE (the first alone fails, as above). Their ensemble's eta_r is LF-DEM's own
/// mean, 127.533, with the scatter's error s / sqrt(3) (the sample deviation of
/// (s, 0, -s) is s, over sqrt(3) realizations), so every quantity agrees: exit 0.
#[test]
fn realizations_are_compared_as_an_ensemble_with_their_scatter_as_error() {
    let tmp = tempfile::tempdir().unwrap();
    let data = reference("data_phi052_mu1.dat");
    let shift = 3.0 * 2f64.sqrt() * 3.175;
    let runs: Vec<std::path::PathBuf> = [shift, 0.0, -shift]
        .iter()
        .enumerate()
        .map(|(k, &d)| {
            let run = tmp.path().join(format!("run-{k}"));
            write_run(&run, &lfdem_rows(&data), d);
            run
        })
        .collect();
    let mut args: Vec<std::ffi::OsString> = runs.iter().map(|r| r.clone().into()).collect();
    args.extend(["--against-lfdem".into(), data.clone().into(), "--from".into(), "1".into(), "--to".into(), "2".into()]);
    let out = run_bin(&args.iter().map(|s| s.as_os_str()).collect::<Vec<_>>());
    let (stdout, stderr) = text(&out);
    println!("{stdout}");
    assert_eq!(out.status.code(), Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("the mean of 3 realizations") && stdout.contains("300 oobleck rows"), "{stdout}");
    let l = line(&stdout, "eta_r (eta0)");
    let se = format!("127.533 +- {:.3}", shift / 3f64.sqrt());
    assert!(l.contains(&se) && l.trim_end().ends_with("yes"), "{l}: expected {se}");
    assert!(stdout.contains("all 9 quantities within 2 combined SE"), "{stdout}");
}

#[test]
fn bad_inputs_and_bad_command_lines_exit_2_and_help_documents_the_statuses() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    write_run(&run, &lfdem_rows(&reference("data_phi052_mu1.dat")), 0.0);
    let missing = tmp.path().join("no_such.dat");
    let out = run_bin(&[
        run.as_os_str(),
        "--against-lfdem".as_ref(),
        missing.as_os_str(),
        "--from".as_ref(),
        "1".as_ref(),
        "--to".as_ref(),
        "2".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).1.contains("no_such.dat"), "{}", text(&out).1);

    let bad = tmp.path().join("bad.dat");
    std::fs::write(&bad, "#1: time\n#2: cumulated shear strain\n0 0\n0.01 x\n").unwrap();
    let out = run_bin(&[
        run.as_os_str(),
        "--against-lfdem".as_ref(),
        bad.as_os_str(),
        "--from".as_ref(),
        "0".as_ref(),
        "--to".as_ref(),
        "0.01".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).1.contains("bad.dat:4"), "{}", text(&out).1);

    let no_run = tmp.path().join("no_such_run");
    let data = reference("data_phi052_mu1.dat");
    let out = run_bin(&[
        no_run.as_os_str(),
        "--against-lfdem".as_ref(),
        data.as_os_str(),
        "--from".as_ref(),
        "1".as_ref(),
        "--to".as_ref(),
        "2".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).1.contains("no_such_run") && text(&out).1.contains("not a run directory"), "{}", text(&out).1);

    // --from without --against-lfdem, --against-lfdem without --to: usage errors, status 2
    for args in [
        vec![run.as_os_str(), "--from".as_ref(), "1".as_ref()],
        vec![run.as_os_str(), "--against-lfdem".as_ref(), data.as_os_str(), "--from".as_ref(), "1".as_ref()],
        vec![
            run.as_os_str(),
            "--against-lfdem".as_ref(),
            data.as_os_str(),
            "--from".as_ref(),
            "1".as_ref(),
            "--to".as_ref(),
            "2".as_ref(),
            "--collect".as_ref(),
        ],
    ] {
        let out = run_bin(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out).1);
    }

    let out = run_bin(&["--help".as_ref()]);
    assert_eq!(out.status.code(), Some(0));
    let help = text(&out).0;
    assert!(
        help.contains("--against-lfdem") && help.contains("Exit status: 0 success; 1 numerical trouble") && help.contains("3 at least one"),
        "{help}"
    );
}
