//! End to end: a tiny shear run piped through oobleck-rdf, oobleck-chains,
//! oobleck-order, oobleck-plot and oobleck-export, with the outputs checked against
//! each other and against the run's own files (finite values, counts that add up,
//! contacts that match interactions.parquet, provenance hashes of the inputs).

use std::path::Path;
use std::process::{Command, Output};

use oobleck_analysis::gsd::GsdFile;
use oobleck_e2e::{binary, make_packing, shear_command};
use oobleck_formats::schema::{interaction_columns, InteractionColumn};
use oobleck_formats::{read_frames, read_interactions, read_table, sha256_file, Column, Provenance, TableWriter, UnitSystem, Value};

fn run(tool: &str, args: &[&str], dir: &Path) -> Output {
    Command::new(binary(tool)).arg(dir).args(args).output().unwrap()
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn shear(dir: &Path) -> std::path::PathBuf {
    let pack = dir.join("p.h5");
    make_packing(&pack, 60, 0.5, 4);
    let out = dir.join("run");
    let o =
        shear_command(&pack, &out, &["time.strain=0.04", "output.series_interval=0.01", "output.frame_interval=0.01"]).output().unwrap();
    ok(&o);
    out
}

#[test]
fn shear_run_through_every_analysis_tool() {
    let dir = tempfile::tempdir().unwrap();
    let r = shear(dir.path());
    let frames = read_frames(&r.join("frames.h5")).unwrap();
    let n = frames.radius.len();
    let inter = read_interactions(&r.join("interactions.parquet")).unwrap();
    let frames_hash = sha256_file(r.join("frames.h5")).unwrap();

    // g(r): the species-pair counts add up to the total in every bin; g finite where expected
    let report = ok(&run("oobleck-rdf", &["--csv", "--skip-strain", "0"], &r));
    assert!(report.starts_with(&format!("skipped strain 0 (skip strain 0): {0} of {0} frames used", frames.len())), "{report}");
    let t = read_table(&r.join("rdf.parquet")).unwrap();
    let (pair, count, ideal, g) = (t.utf8("pair").unwrap(), t.i64("count").unwrap(), t.f64("ideal").unwrap(), t.f64("g").unwrap());
    let bins = pair.iter().filter(|p| *p == "all").count();
    assert!(bins > 10);
    for k in 0..bins {
        let parts: i64 = (1..pair.len() / bins).map(|s| count[s * bins + k]).sum();
        assert_eq!(parts, count[k], "bin {k}: species pairs add up to the total");
        let ip: f64 = (1..pair.len() / bins).map(|s| ideal[s * bins + k]).sum();
        assert!((ip - ideal[k]).abs() <= 1e-9 * ideal[k].max(1.0));
        assert!(ideal[k] > 0.0 && g[k].is_finite() && g[k] >= 0.0);
    }
    assert!(r.join("rdf.csv").exists() && r.join("rdf_angular.csv").exists() && r.join("contact_angles.csv").exists());
    let prov = t.provenance().unwrap();
    assert_eq!(prov.tool, "oobleck-rdf");
    assert!(prov.inputs.iter().any(|(_, h)| *h == frames_hash), "rdf.parquet records the frames' hash");
    assert!(
        prov.parameters.contains("bins") && prov.parameters.contains("skip_strain = 0.0") && prov.parameters.contains("skip_rule"),
        "{}",
        prov.parameters
    );
    // the contact angles count the pairs with negative gap, all of which are in the angular map
    let ca = read_table(&r.join("contact_angles.parquet")).unwrap();
    let overlaps: i64 = ca.i64("count").unwrap().iter().sum();
    let ang = read_table(&r.join("rdf_angular.parquet")).unwrap();
    let map_total: i64 = ang.i64("count").unwrap().iter().sum();
    assert!(overlaps <= map_total);
    let gap_dir = r.join("gap");
    ok(&run("oobleck-rdf", &["--skip-strain", "0", "--variable", "gap", "--out-dir", gap_dir.to_str().unwrap()], &r));
    let tg = read_table(&gap_dir.join("rdf.parquet")).unwrap();
    assert_eq!(tg.meta("oobleck.rdf.variable"), Some("gap"));
    assert!(tg.f64("gap").unwrap().iter().all(|x| x.is_finite()));

    // chains: the contacts of each frame are the rows with contact_state > 0
    ok(&run("oobleck-chains", &["--skip-strain", "0"], &r));
    let c = read_table(&r.join("chains.parquet")).unwrap();
    for (k, f) in c.i64("frame").unwrap().iter().enumerate() {
        let expect = inter.rows.iter().filter(|x| x.frame == *f && x.contact_state > 0).count() as i64;
        assert_eq!(c.i64("contacts").unwrap()[k], expect, "frame {f}");
        let z = c.f64("z").unwrap()[k];
        assert!((z - 2.0 * expect as f64 / n as f64).abs() < 1e-12);
        assert!(c.f64("z_nonrattler").unwrap()[k].is_finite());
        let rf = c.f64("rattler_fraction").unwrap()[k];
        assert!((0.0..=1.0).contains(&rf));
        if expect > 0 {
            assert_eq!(c.f64("frictional_fraction").unwrap()[k], 0.0, "this run is frictionless");
            assert!(c.f64("fabric_anisotropy").unwrap()[k].is_finite());
            let tr = c.f64("fabric_xx").unwrap()[k] + c.f64("fabric_yy").unwrap()[k] + c.f64("fabric_zz").unwrap()[k];
            assert!((tr - 1.0).abs() < 1e-9);
        }
    }
    let total_contacts: i64 = c.i64("contacts").unwrap().iter().sum();
    let fd = read_table(&r.join("force_distribution.parquet")).unwrap();
    let binned: i64 = fd.i64("count").unwrap().iter().sum();
    let outside: i64 =
        ["oobleck.force.below_zero", "oobleck.force.above_max"].iter().map(|k| fd.meta(k).unwrap().parse::<i64>().unwrap()).sum();
    assert_eq!(binned + outside, total_contacts, "every contact force is counted once");
    let prov = c.provenance().unwrap();
    assert_eq!(prov.inputs.len(), 2, "frames.h5 and interactions.parquet");

    // order: finite, in range; the density profile integrates to N / V
    ok(&run("oobleck-order", &["--skip-strain", "0", "--every", "2"], &r));
    let o = read_table(&r.join("order.parquet")).unwrap();
    assert_eq!(o.len(), frames.len().div_ceil(2));
    for q in o.f64("q6_global").unwrap().iter().chain(o.f64("q6_local_mean").unwrap()) {
        assert!(q.is_finite() && (0.0..=1.0).contains(q), "q6 = {q}");
    }
    for x in o.f64("crystal_fraction").unwrap() {
        assert!((0.0..=1.0).contains(x));
    }
    let p = read_table(&r.join("density_profile.parquet")).unwrap();
    let (d, y) = (p.f64("density").unwrap(), p.f64("y").unwrap());
    let dy = y[1] - y[0];
    let b = frames.simbox(0);
    let integral: f64 = d.iter().sum::<f64>() * dy / b.ly;
    assert!((integral - n as f64 / b.measure()).abs() < 1e-9 * integral);

    // plots of every analysis output
    let plots: [(&str, &str); 5] = [
        ("series", "series.parquet"),
        ("rdf", "rdf.parquet"),
        ("rdf-map", "rdf_angular.parquet"),
        ("force", "force_distribution.parquet"),
        ("clusters", "cluster_sizes.parquet"),
    ];
    for (what, file) in plots {
        let png = r.join(format!("{what}.png"));
        let o = Command::new(binary("oobleck-plot"))
            .arg(what)
            .arg(r.join(file))
            .arg("-o")
            .arg(&png)
            .args(["--width", "500", "--height", "400"])
            .output()
            .unwrap();
        if what == "clusters" && read_table(&r.join(file)).unwrap().is_empty() {
            continue;
        }
        ok(&o);
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 500, "{what}");
    }
    let o = Command::new(binary("oobleck-plot")).arg("slice").arg(&r).arg("-o").arg(r.join("slice.svg")).output().unwrap();
    ok(&o);

    // export: the GSD bonds are the contacts of each frame
    ok(&run("oobleck-export", &["--skip-strain", "0"], &r));
    let gsd = GsdFile::read(&r.join("frames.gsd")).unwrap();
    assert_eq!(gsd.frames() as usize, frames.len());
    for (k, contacts) in c.i64("contacts").unwrap().iter().enumerate() {
        assert_eq!(gsd.u32s(k as u64, "bonds/N").unwrap()[0] as i64, *contacts);
        assert_eq!(gsd.u32s(k as u64, "particles/N").unwrap()[0] as usize, n);
    }
}

#[test]
fn analysis_tools_refuse_bad_input_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    for tool in ["oobleck-rdf", "oobleck-order", "oobleck-chains"] {
        let o = run(tool, &[], &dir.path().join("none"));
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && e.contains("none") && !e.contains("panicked"), "{tool}: {e}");
    }
    let r = shear(dir.path());
    for (tool, args, words) in [
        ("oobleck-rdf", vec!["--max", "100", "--skip-strain", "0"], vec!["--max", "100", "half the smallest periodic box edge"]),
        ("oobleck-rdf", vec!["--bins", "0", "--skip-strain", "0"], vec!["--bins", ">= 1"]),
        ("oobleck-order", vec!["--cutoff-factor", "0.5", "--skip-strain", "0"], vec!["--cutoff-factor", "0.5"]),
        ("oobleck-order", vec!["--skip-strain", "5"], vec!["frames.h5", "--skip-strain"]),
        // the default transient rule (strain 1 or 20 % of the frames) drops every frame of a short run
        ("oobleck-rdf", vec![], vec!["frames.h5", "no frame selected", "strain 1", "--skip-strain 0 keeps them all"]),
        ("oobleck-chains", vec!["--threshold=-1", "--skip-strain", "0"], vec!["--threshold", ">= 0"]),
        ("oobleck-chains", vec!["--every", "0", "--skip-strain", "0"], vec!["--every"]),
    ] {
        let o = run(tool, &args, &r);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && !e.contains("panicked"), "{tool} {args:?}: {e}");
        for w in words {
            assert!(e.contains(w), "{tool} {args:?}: {e} should name {w}");
        }
    }
    // an interactions table without f_contact_normal: the error names the file and the column
    let t = read_interactions(&r.join("interactions.parquet")).unwrap();
    let dropped = InteractionColumn::FContactNormal.name();
    let bad = dir.path().join("bad");
    std::fs::create_dir(&bad).unwrap();
    std::fs::copy(r.join("frames.h5"), bad.join("frames.h5")).unwrap();
    let cols: Vec<Column> = interaction_columns(UnitSystem::Rate).into_iter().filter(|c| c.name != dropped).collect();
    let mut w =
        TableWriter::create(&bad.join("interactions.parquet"), cols, &Provenance::new("test", "0", ""), Some(UnitSystem::Rate)).unwrap();
    for row in &t.rows {
        let v: Vec<Value> = row.fields(UnitSystem::Rate).into_iter().filter(|(c, _)| c.name != dropped).map(|(_, v)| v).collect();
        w.push_row(&v).unwrap();
    }
    w.finish().unwrap();
    let o = run("oobleck-chains", &["--skip-strain", "0"], &bad);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("interactions.parquet") && e.contains("f_contact_normal"), "{e}");
}

/// The `skip_strain` and `skip_rule` that `tool`'s table `file` records in its provenance.
fn skip_of(file: &Path) -> (toml::Value, String) {
    let p: toml::Table = read_table(file).unwrap().provenance().unwrap().parameters.parse().unwrap();
    (p["skip_strain"].clone(), p["skip_rule"].as_str().unwrap().to_string())
}

/// Without `--skip-strain` oobleck-viscosity (on the series rows), oobleck-rdf (on the
/// frames) and oobleck-accuracy (on the reference's rows) drop the same start-up transient,
/// by the same rule, and say so in their provenance; the flag's help is one text.
#[test]
fn the_default_transient_rule_is_the_same_in_every_tool() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 60, 0.4, 3);
    // a scene directory of oobleck-accuracy: the run is its own reference
    let r = dir.path().join("scene").join("reference");
    let sets = ["time.strain=1.3", "output.series_interval=0.02", "output.frame_interval=0.1"];
    ok(&shear_command(&pack, &r, &sets).output().unwrap());
    ok(&run("oobleck-viscosity", &[], &r));
    ok(&run("oobleck-rdf", &[], &r));
    let variants = dir.path().join("variants.txt");
    std::fs::write(&variants, "reference *\n").unwrap();
    let accuracy = dir.path().join("accuracy.parquet");
    ok(&Command::new(binary("oobleck-accuracy"))
        .arg("--variants")
        .arg(&variants)
        .arg("--scene")
        .arg(format!("s={}", r.parent().unwrap().display()))
        .arg("-o")
        .arg(&accuracy)
        .output()
        .unwrap());

    let (v_skip, v_rule) = skip_of(&r.join("viscosity.parquet"));
    let (f_skip, f_rule) = skip_of(&r.join("rdf.parquet"));
    let (a_skip, a_rule) = skip_of(&accuracy);
    let v_skip = v_skip.as_array().unwrap()[0].as_float().unwrap();
    let f_skip = f_skip.as_float().unwrap();
    let a_skip = a_skip["s"].as_float().unwrap();
    // strain 1 (the larger part of the rule here: 20 % of 65 rows or 14 frames is less)
    for (tool, s) in [("oobleck-viscosity", v_skip), ("oobleck-rdf", f_skip), ("oobleck-accuracy", a_skip)] {
        assert!((s - 1.0).abs() < 1e-9, "{tool} skipped strain {s}");
    }
    assert!(
        v_rule == f_rule && f_rule == a_rule && v_rule.contains("strain 1") && v_rule.contains("20 %"),
        "{v_rule} / {f_rule} / {a_rule}"
    );
    // explicit: each records the strain it was given
    ok(&run("oobleck-viscosity", &["--skip-strain", "0.5"], &r));
    ok(&run("oobleck-rdf", &["--skip-strain", "0.5"], &r));
    let (v_skip, v_rule) = skip_of(&r.join("viscosity.parquet"));
    let (f_skip, f_rule) = skip_of(&r.join("rdf.parquet"));
    assert!((v_skip.as_array().unwrap()[0].as_float().unwrap() - 0.5).abs() < 1e-9 && (f_skip.as_float().unwrap() - 0.5).abs() < 1e-9);
    assert_eq!((v_rule.as_str(), f_rule.as_str()), ("skip strain 0.5", "skip strain 0.5"));

    // clap may lay the help out over several lines: compared with the whitespace collapsed
    let help = |tool: &str| {
        let h = String::from_utf8_lossy(&Command::new(binary(tool)).arg("--help").output().unwrap().stdout).into_owned();
        h.split_whitespace().collect::<Vec<_>>().join(" ")
    };
    let v = help("oobleck-viscosity");
    let start = v.find("--skip-strain <S> ").expect("viscosity documents --skip-strain");
    let text = &v[start..start + v[start..].find(']').unwrap() + 1];
    assert!(text.contains("skip max(strain 1, 20 % of the rows)"), "{text}");
    for tool in ["oobleck-rdf", "oobleck-order", "oobleck-chains", "oobleck-export", "oobleck-accuracy"] {
        assert!(help(tool).contains(text), "{tool} --help lacks {text:?}");
    }
}
