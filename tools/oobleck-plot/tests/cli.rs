//! `oobleck-plot` on synthetic tables and a synthetic run: every figure is written,
//! non-empty, with the pixel size asked for (read from the PNG IHDR chunk, or the
//! SVG root element); bad input fails with a message naming the file and column.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use oobleck_formats::schema::InteractionRow;
use oobleck_formats::{Column, FrameRef, FramesWriter, Provenance, TableWriter, Value};
use oobleck_geometry::particles::Particles;
use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};

const BIN: &str = env!("CARGO_BIN_EXE_oobleck-plot");

fn table(path: &Path, columns: Vec<Column>, rows: Vec<Vec<Value>>, meta: &[(&str, &str)]) {
    let mut w = TableWriter::create(path, columns, &Provenance::new("test", "0", ""), None).unwrap();
    for (k, v) in meta {
        w.set_metadata(*k, *v);
    }
    for r in rows {
        w.push_row(&r).unwrap();
    }
    w.finish().unwrap();
}

fn plot(args: &[&str], input: &Path, out: &Path, size: (u32, u32)) -> Output {
    let mut c = Command::new(BIN);
    c.arg(args[0]).arg(input).args(&args[1..]).arg("-o").arg(out).args(["--width", &size.0.to_string(), "--height", &size.1.to_string()]);
    c.output().unwrap()
}

/// Width and height from a PNG file: 8-byte signature, then the IHDR chunk
/// (length, "IHDR", u32 width, u32 height, big-endian).
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "PNG signature of {}", path.display());
    assert_eq!(&b[12..16], b"IHDR");
    (u32::from_be_bytes(b[16..20].try_into().unwrap()), u32::from_be_bytes(b[20..24].try_into().unwrap()))
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn tables(dir: &Path) -> Vec<(&'static str, PathBuf)> {
    let series = dir.join("series.parquet");
    table(
        &series,
        vec![
            Column::f64("strain", "1"),
            Column::f64("eta_r", "eta0"),
            Column::f64("eta_hydro", "eta0"),
            Column::f64("eta_contact", "eta0"),
            Column::f64("n1", "eta0 gamma_dot"),
        ],
        (0..20)
            .map(|k| {
                let e = 10.0 + (k as f64).sin();
                vec![Value::F64(0.1 * k as f64), Value::F64(e), Value::F64(0.4 * e), Value::F64(0.6 * e), Value::F64(-1.0)]
            })
            .collect(),
        &[],
    );
    let flow = dir.join("flow.parquet");
    table(
        &flow,
        vec![Column::f64("phi", "1"), Column::f64("eta_r", "eta0"), Column::f64("eta_r_err", "eta0")],
        [(0.4, 5.0, 0.3), (0.5, 12.0, 1.0), (0.55, 30.0, 4.0)]
            .iter()
            .map(|&(a, b, c)| vec![Value::F64(a), Value::F64(b), Value::F64(c)])
            .collect(),
        &[],
    );
    let rdf = dir.join("rdf.parquet");
    let mut rows = Vec::new();
    for pair in ["all", "0-0"] {
        for k in 0..50 {
            let r = 0.1 * k as f64;
            rows.push(vec![Value::Utf8(pair.into()), Value::F64(r), Value::F64(1.0 + (-(r - 2.0).powi(2)).exp())]);
        }
    }
    table(&rdf, vec![Column::utf8("pair"), Column::f64("r", "a"), Column::f64("g", "1")], rows, &[("oobleck.rdf.variable", "r")]);
    let map = dir.join("rdf_angular.parquet");
    let mut rows = Vec::new();
    for kr in 0..10 {
        for kt in 0..12 {
            let th = std::f64::consts::PI / 12.0;
            rows.push(vec![
                Value::F64(0.5 * kr as f64),
                Value::F64(0.5 * (kr + 1) as f64),
                Value::F64(kt as f64 * th),
                Value::F64((kt + 1) as f64 * th),
                Value::F64(1.0 + (kt as f64 * th).sin()),
            ]);
        }
    }
    table(&map, ["r_lo", "r_hi", "theta_lo", "theta_hi", "g"].iter().map(|n| Column::f64(*n, "")).collect(), rows, &[]);
    let force = dir.join("force_distribution.parquet");
    table(
        &force,
        vec![Column::f64("x", "1"), Column::f64("p", "1")],
        (0..30).map(|k| vec![Value::F64(0.1 * k as f64 + 0.05), Value::F64((-(0.1 * k as f64)).exp())]).collect(),
        &[],
    );
    let clusters = dir.join("cluster_sizes.parquet");
    table(
        &clusters,
        vec![Column::i64("size", "particles"), Column::f64("fraction", "1")],
        (2..12).map(|s| vec![Value::I64(s), Value::F64(1.0 / (s * s) as f64)]).collect(),
        &[],
    );
    vec![("series", series), ("flow-curve", flow), ("rdf", rdf), ("rdf-map", map), ("force", force), ("clusters", clusters)]
}

#[test]
fn every_figure_is_written_with_the_asked_size() {
    let dir = tempfile::tempdir().unwrap();
    for (k, (what, input)) in tables(dir.path()).iter().enumerate() {
        let size = (640 + 10 * k as u32, 480 + 5 * k as u32);
        let png = dir.path().join(format!("{what}.png"));
        ok(&plot(&[what], input, &png, size));
        assert_eq!(png_size(&png), size, "{what}");
        assert!(std::fs::metadata(&png).unwrap().len() > 2000, "{what}: a picture, not an empty image");
        let bytes = std::fs::read(&png).unwrap();
        let hash = oobleck_formats::sha256_file(input).unwrap();
        assert!(bytes.windows(b"oobleck.tool".len()).any(|w| w == b"oobleck.tool"), "{what}: provenance in tEXt");
        assert!(bytes.windows(64).any(|w| w == hash.as_bytes()), "{what}: the input's hash in the PNG");
        let svg = dir.path().join(format!("{what}.svg"));
        ok(&plot(&[what], input, &svg, size));
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(
            text.contains("<svg") && text.contains(&format!("width=\"{}\"", size.0)) && text.contains(&format!("height=\"{}\"", size.1)),
            "{what}"
        );
        assert!(text.contains("<polyline") || text.contains("<polygon") || text.contains("<path"), "{what}: something drawn");
        assert!(text.contains("oobleck.input.0.sha256"), "{what}: provenance in the SVG comment");
    }
}

#[test]
fn slice_of_a_frame_with_contact_forces() {
    let dir = tempfile::tempdir().unwrap();
    let particles = Particles { position: vec![Vec3::zeros(); 3], radius: vec![1.0, 1.0, 1.4], species: vec![0, 0, 1] };
    let prov = Provenance::new("test", "0", "");
    let mut fw =
        FramesWriter::create(&dir.path().join("frames.h5"), &particles, Dim::Two, false, oobleck_formats::UnitSystem::Rate, &prov).unwrap();
    let b = SimBox::new_2d(10.0, 10.0, 2.0);
    let pos = vec![Vec3::new(3.0, 3.0, 0.0), Vec3::new(4.9, 3.0, 0.0), Vec3::new(4.9, 5.3, 0.0)];
    fw.append(&FrameRef {
        step: 0,
        time: 0.0,
        strain: 0.0,
        simbox: &b,
        positions: &pos,
        velocities: &[Vec3::zeros(); 3],
        angular_velocities: None,
        images: &[[0; 3]; 3],
    })
    .unwrap();
    fw.finish().unwrap();
    let mut t = TableWriter::create(
        &dir.path().join("interactions.parquet"),
        oobleck_formats::schema::interaction_columns(oobleck_formats::UnitSystem::Rate),
        &prov,
        Some(oobleck_formats::UnitSystem::Rate),
    )
    .unwrap();
    for (i, j, n, gap, f) in [(0u32, 1u32, Vec3::x(), -0.05, 3.0), (1, 2, Vec3::y(), -2.0 * 0.1 / 2.4, 1.0)] {
        let row = InteractionRow { i, j, gap, normal: [n.x, n.y, n.z], f_contact_normal: f, contact_state: 1, ..Default::default() };
        t.push_row(&row.values()).unwrap();
    }
    t.finish().unwrap();
    let png = dir.path().join("slice.png");
    ok(&plot(&["slice"], dir.path(), &png, (500, 500)));
    assert_eq!(png_size(&png), (500, 500));
    let o = plot(&["slice", "--frame", "3"], dir.path(), &png, (500, 500));
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--frame = 3"), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn bad_input_names_file_column_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let t = tables(dir.path());
    let out = dir.path().join("x.png");
    let o = plot(&["series", "--y", "nope"], &t[0].1, &out, (400, 300));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("series.parquet") && e.contains("nope") && !e.contains("panicked"), "{e}");
    let o = plot(&["rdf"], &dir.path().join("missing.parquet"), &out, (400, 300));
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("missing.parquet"));
    let o = plot(&["force"], &t[4].1, &dir.path().join("x.jpg"), (400, 300));
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains(".png or .svg"));
    let o = plot(&["force"], &t[4].1, &out, (20, 300));
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("[100, 10000]"));
    assert!(!out.exists(), "nothing written on failure");
}

/// Several columns in one figure: one line each with its name in the legend (read from the
/// SVG), the axis labelled with their shared unit; columns of different units are refused.
#[test]
fn several_columns_of_a_series_in_one_figure() {
    let dir = tempfile::tempdir().unwrap();
    let t = tables(dir.path());
    let out = dir.path().join("parts.svg");
    let o = plot(&["series", "--y", "eta_r,eta_hydro,eta_contact"], &t[0].1, &out, (600, 400));
    ok(&o);
    let svg = std::fs::read_to_string(&out).unwrap();
    // the texts of the figure (plotters writes each on a line of its own)
    let texts: Vec<&str> =
        svg.split("<text").skip(1).map(|t| t.split('>').nth(1).unwrap_or("").split('<').next().unwrap().trim()).collect();
    for name in ["eta_r", "eta_hydro", "eta_contact"] {
        assert!(texts.contains(&name), "legend entry {name} in {texts:?}");
    }
    assert!(texts.contains(&"eta_r, eta_hydro, eta_contact / eta0"), "the axis names the columns and their unit: {texts:?}");
    let o = plot(&["series", "--y", "eta_r,n1"], &t[0].1, &dir.path().join("mixed.svg"), (600, 400));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("different units") && e.contains("n1"), "{e}");
}
