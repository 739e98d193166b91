//! LF-DEM import: axes mapping on known spheres, 2D files, scaling, Lees-Edwards offset,
//! round trip with the writer, line numbers of malformed lines, and a proptest that
//! arbitrary input never panics.

use oobleck_geometry::Dim;
use oobleck_geometry::Vec3;
use oobleck_packing::lfdem::{parse_lfdem, read_lfdem, to_lfdem_string, LfdemError};
use oobleck_packing::{generate, PackSpec};
use proptest::prelude::*;
use std::io::Write;

const HEADER: &str = "# np1 np2 vf lx ly lz vf1 vf2 disp\n";

/// 3D file, radii 0.5 (two spheres) and 0.7 (one), lx = 10, ly = 8 (vorticity), lz = 6 (gradient), disp = 25.
fn small_3d() -> String {
    format!("{HEADER}# 2 1 0.05 10 8 6 0.03 0.02 25\n1.0 2.0 3.0 0.5\n4.5 7.5 0.25 0.5\n9.0 1.0 5.0 0.7\n")
}

#[test]
fn axes_units_and_offset_are_mapped() {
    let mut file = tempfile::NamedTempFile::new().unwrap();
    file.write_all(small_3d().as_bytes()).unwrap();
    let cfg = read_lfdem(file.path()).unwrap();
    let (b, p) = (&cfg.simbox, &cfg.particles);
    assert_eq!(cfg.scale, 2.0);
    assert_eq!(b.dim, Dim::Three);
    // ours: lx = lx, ly = lz_lfdem, lz = ly_lfdem, all times 2
    assert_eq!((b.lx, b.ly, b.lz), (20.0, 12.0, 16.0));
    // disp 25 -> 50 a -> 50 mod 20 = 10
    assert_eq!(b.le_offset, 10.0);
    // sphere (1, 2, 3) -> ours (x, z, y) * 2 = (2, 6, 4)
    assert_eq!(p.position[0], Vec3::new(2.0, 6.0, 4.0));
    assert_eq!(p.position[1], Vec3::new(9.0, 0.5, 15.0));
    assert_eq!(p.radius, vec![1.0, 1.0, 1.4]);
    assert_eq!(p.species, vec![0, 0, 1]);
    assert_eq!((cfg.header.np1, cfg.header.np2, cfg.header.vf1, cfg.header.disp), (2, 1, Some(0.03), 25.0));
}

#[test]
fn two_d_monolayer_file() {
    let text = format!("{HEADER}# 1 2 0.5 12 0 9 0.2 0.3 -1\n3 0 4 1\n5 0 8.5 1.4\n11.5 0 0.5 1.4\n");
    let cfg = parse_lfdem(&text).unwrap();
    let b = &cfg.simbox;
    assert_eq!(b.dim, Dim::Two);
    assert_eq!((b.lx, b.ly), (12.0, 9.0));
    assert_eq!(b.lz, 2.8, "slab thickness = 2 a_max");
    assert_eq!(b.le_offset, 11.0, "-1 mod 12");
    assert_eq!(cfg.particles.position[1], Vec3::new(5.0, 8.5, 0.0));
    assert!(cfg.particles.position.iter().all(|r| r.z == 0.0));
    assert_eq!(cfg.particles.species, vec![0, 1, 1]);
}

#[test]
fn header_fields_by_name_and_spheres_wrapped() {
    // fields in another order, vf1/vf2 absent, an unknown extra field; a sphere at x = lx
    let text = "# lx ly lz np1 np2 vf disp extra\n# 10 10 10 2 0 0.01 0 7\n10 1 1 1\n2 2 2 1\n\n";
    let cfg = parse_lfdem(text).unwrap();
    assert_eq!(cfg.particles.position[0].x, 0.0);
    assert_eq!(cfg.header.vf1, None);
}

#[test]
fn generated_packing_round_trips_exactly() {
    let spec = PackSpec { n: 60, ..Default::default() };
    let (mut b, p, _) = generate(&spec).unwrap();
    b.le_offset = 1.25;
    let text = to_lfdem_string(&b, &p).unwrap();
    let cfg = parse_lfdem(&text).unwrap();
    assert_eq!(cfg.scale, 1.0);
    assert_eq!(cfg.simbox, b);
    assert_eq!(cfg.particles, p);
    let spec2 = PackSpec { n: 60, dim: Dim::Two, phi: 0.7, ..Default::default() };
    let (b2, p2, _) = generate(&spec2).unwrap();
    let cfg2 = parse_lfdem(&to_lfdem_string(&b2, &p2).unwrap()).unwrap();
    assert_eq!(cfg2.simbox, b2);
    assert_eq!(cfg2.particles, p2);
}

/// A malformed file, the line its error must name, and a check of the error variant.
type Case = (String, usize, fn(&LfdemError) -> bool);

fn line_of(e: &LfdemError) -> Option<usize> {
    match e {
        LfdemError::MissingHeader { line, .. }
        | LfdemError::FieldCount { line, .. }
        | LfdemError::BadNumber { line, .. }
        | LfdemError::BadRadius { line, .. }
        | LfdemError::OffPlane { line, .. }
        | LfdemError::ParticleCount { line, .. }
        | LfdemError::Overflow { line, .. } => Some(*line),
        LfdemError::HeaderMismatch { .. } | LfdemError::BadHeaderValue { .. } => Some(2),
        LfdemError::MissingField { .. } => Some(1),
        LfdemError::Io { .. } => None,
    }
}

#[test]
fn malformed_lines_report_their_line_number() {
    let good = small_3d();
    let lines: Vec<&str> = good.lines().collect();
    let with_line = |k: usize, replacement: &str| {
        let mut l = lines.clone();
        l[k - 1] = replacement;
        l.join("\n")
    };
    let cases: Vec<Case> = vec![
        (with_line(4, "4.5 7.5 0.25"), 4, |e| matches!(e, LfdemError::FieldCount { found: 3, .. })),
        (with_line(5, "9.0 1.0 5.0 0.7 3"), 5, |e| matches!(e, LfdemError::FieldCount { found: 5, .. })),
        (with_line(3, "1.0 two 3.0 0.5"), 3, |e| matches!(e, LfdemError::BadNumber { column: 2, .. })),
        (with_line(4, "4.5 7.5 nan 0.5"), 4, |e| matches!(e, LfdemError::BadNumber { column: 3, .. })),
        (with_line(5, "9.0 1.0 5.0 -0.7"), 5, |e| matches!(e, LfdemError::BadRadius { .. })),
        (with_line(5, "9.0 1.0 5.0 0"), 5, |e| matches!(e, LfdemError::BadRadius { .. })),
        (with_line(1, "np1 np2 vf lx ly lz vf1 vf2 disp"), 1, |e| matches!(e, LfdemError::MissingHeader { .. })),
        (with_line(2, "2 1 0.05 10 8 6 0.03 0.02 25"), 2, |e| matches!(e, LfdemError::MissingHeader { .. })),
        (with_line(2, "# 2 1 0.05 10 8 6 0.03 0.02"), 2, |e| matches!(e, LfdemError::HeaderMismatch { names: 9, values: 8 })),
        (with_line(2, "# 2.5 1 0.05 10 8 6 0.03 0.02 25"), 2, |e| matches!(e, LfdemError::BadHeaderValue { name, .. } if name == "np1")),
        (with_line(2, "# 2 1 0.05 -10 8 6 0.03 0.02 25"), 2, |e| matches!(e, LfdemError::BadHeaderValue { name, .. } if name == "lx")),
        (with_line(2, "# 2 1 0.05 10 8 6 0.03 0.02 inf"), 2, |e| matches!(e, LfdemError::BadHeaderValue { name, .. } if name == "disp")),
        (with_line(1, "# np1 np2 vf lx ly lz vf1 vf2 shift"), 1, |e| matches!(e, LfdemError::MissingField { name: "disp" })),
        (with_line(2, "# 2 2 0.05 10 8 6 0.03 0.02 25"), 5, |e| matches!(e, LfdemError::ParticleCount { expected: 4, found: 3, .. })),
        (with_line(2, "# 1 1 0.05 10 8 6 0.03 0.02 25"), 5, |e| matches!(e, LfdemError::ParticleCount { expected: 2, found: 3, .. })),
        (with_line(2, "# 2 1 0.05 10 0 6 0.03 0.02 25"), 3, |e| matches!(e, LfdemError::OffPlane { .. })),
        (String::new(), 1, |e| matches!(e, LfdemError::MissingHeader { .. })),
    ];
    for (text, line, kind) in cases {
        let e = parse_lfdem(&text).expect_err(&text);
        assert!(kind(&e), "wrong error kind for\n{text}\n-> {e:?}");
        assert_eq!(line_of(&e), Some(line), "wrong line for\n{text}\n-> {e}");
        assert!(e.to_string().contains(&format!("line {line}")), "message lacks the line number: {e}");
    }
}

#[test]
fn missing_file_is_an_io_error() {
    let e = read_lfdem(std::path::Path::new("/nonexistent/oobleck/config.dat")).unwrap_err();
    assert!(matches!(e, LfdemError::Io { .. }));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn arbitrary_text_never_panics(text in "\\PC*") {
        let _ = parse_lfdem(&text);
    }

    #[test]
    fn arbitrary_structured_input_never_panics(
        header in prop::collection::vec("[-0-9.eE+a-z]{0,6}", 0..11),
        lines in prop::collection::vec(prop::collection::vec("[-0-9.eEinfa]{0,5}", 0..6), 0..8),
        names_ok in any::<bool>(),
    ) {
        let names = if names_ok { "# np1 np2 vf lx ly lz vf1 vf2 disp".to_string() } else { format!("# {}", header.join(" ")) };
        let mut text = format!("{names}\n# {}\n", header.join(" "));
        for l in &lines {
            text.push_str(&l.join(" "));
            text.push('\n');
        }
        let _ = parse_lfdem(&text);
    }

    #[test]
    fn valid_random_files_parse_and_map(
        spheres in prop::collection::vec((0.0f64..10.0, 0.0f64..8.0, 0.0f64..6.0, 0.3f64..2.0), 1..20),
        np1_frac in 0.0f64..1.0, disp in -100.0f64..100.0,
    ) {
        let np1 = ((spheres.len() as f64) * np1_frac) as usize;
        let mut text = format!("{HEADER}# {np1} {} 0.1 10 8 6 0.05 0.05 {disp}\n", spheres.len() - np1);
        for (x, y, z, a) in &spheres {
            text.push_str(&format!("{x} {y} {z} {a}\n"));
        }
        let cfg = parse_lfdem(&text).unwrap();
        let a_min = spheres.iter().map(|s| s.3).fold(f64::INFINITY, f64::min);
        prop_assert_eq!(cfg.scale, 1.0 / a_min);
        let b = &cfg.simbox;
        prop_assert!(b.le_offset >= 0.0 && b.le_offset < b.lx);
        for (k, (r, s)) in cfg.particles.position.iter().zip(&spheres).enumerate() {
            prop_assert!(r.x >= 0.0 && r.x < b.lx && r.y >= 0.0 && r.y < b.ly && r.z >= 0.0 && r.z < b.lz);
            // spheres already inside the box keep their coordinates, swapped and scaled
            if s.2 * cfg.scale < b.ly && s.0 * cfg.scale < b.lx {
                prop_assert_eq!(r.y, s.2 * cfg.scale);
                prop_assert_eq!(r.z, s.1 * cfg.scale);
            }
            prop_assert_eq!(cfg.particles.species[k], u32::from(k >= np1));
        }
    }
}

/// A subnormal radius makes 1/radius infinite, and huge coordinates overflow when divided
/// by a small radius: both are errors naming the line of the smallest sphere, never a
/// configuration with infinite or NaN lengths.
#[test]
fn overflowing_lengths_are_errors() {
    let e = parse_lfdem("# np1 np2 vf lx ly lz disp\n# 2 0 0.1 10 8 6 0\n1 2 3 1\n4 5 1 1e-320\n").unwrap_err();
    assert!(matches!(e, LfdemError::Overflow { line: 4, what: "1/radius", .. }), "{e}");
    let e = parse_lfdem("# np1 np2 vf lx ly lz disp\n# 1 1 0.1 1e300 8 6 0\n1 2 3 1e-10\n4 5 1 1\n").unwrap_err();
    assert!(matches!(e, LfdemError::Overflow { line: 3, what: "a box edge", .. }), "{e}");
    assert!(e.to_string().starts_with("line 3: with the smallest radius"), "{e}");
}
