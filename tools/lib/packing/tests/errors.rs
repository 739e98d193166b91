//! Every bad packing input gives its own error variant naming the field and range,
//! returned, never a panic.

use oobleck_geometry::Dim;
use oobleck_packing::{generate, parse_species, PackError, PackSpec, Species, PHI_MAX_2D, PHI_MAX_3D};

fn err(spec: PackSpec) -> PackError {
    match generate(&spec) {
        Ok(_) => panic!("{spec:?} should fail"),
        Err(e) => {
            assert!(!e.to_string().is_empty());
            e
        }
    }
}

#[test]
fn particle_count() {
    for n in [0, 1] {
        assert!(matches!(err(PackSpec { n, ..Default::default() }), PackError::ParticleCount { min: 2, .. }));
    }
}

#[test]
fn phi_range() {
    for phi in [0.0, -0.1, f64::NAN, f64::INFINITY, PHI_MAX_3D + 1e-9, 0.7, 1.0] {
        let e = err(PackSpec { phi, ..Default::default() });
        assert!(matches!(e, PackError::PhiOutOfRange { max, dim: Dim::Three, .. } if max == PHI_MAX_3D), "{phi}: {e}");
        assert!(e.to_string().contains("volume fraction"));
    }
    let e = err(PackSpec { phi: PHI_MAX_2D + 1e-6, dim: Dim::Two, ..Default::default() });
    assert!(matches!(e, PackError::PhiOutOfRange { max, dim: Dim::Two, .. } if max == PHI_MAX_2D));
    assert!(e.to_string().contains("area fraction"));
}

#[test]
fn species_table() {
    let sp = |v: &[(f64, f64)]| v.iter().map(|&(radius, volume_share)| Species { radius, volume_share }).collect::<Vec<_>>();
    let with = |species| PackSpec { species, ..Default::default() };
    assert!(matches!(err(with(vec![])), PackError::NoSpecies));
    assert!(matches!(err(with(sp(&[(1.0, 1.0 / 9.0); 9]))), PackError::TooManySpecies { count: 9, max: 8 }));
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(err(with(sp(&[(1.0, 0.5), (bad, 0.5)]))), PackError::BadRadius { index: 1, .. }), "{bad}");
    }
    for bad in [0.0, -0.5, 1.5, f64::NAN] {
        assert!(matches!(err(with(sp(&[(1.0, bad), (1.4, 0.5)]))), PackError::BadShare { index: 0, .. }), "{bad}");
    }
    assert!(matches!(err(with(sp(&[(1.0, 0.5), (1.4, 0.4)]))), PackError::SharesDoNotSum { .. }));
    assert!(matches!(err(with(sp(&[(1.0, 0.5), (1.4, 0.5 + 2e-9)]))), PackError::SharesDoNotSum { .. }));
    // within the 1e-9 tolerance is accepted
    assert!(generate(&PackSpec { n: 40, ..with(sp(&[(1.0, 0.5), (1.4, 0.5 + 5e-10)])) }).is_ok());
}

#[test]
fn aspect() {
    for (axis, bad) in [(0, 0.0), (1, -2.0), (2, f64::NAN)] {
        let mut aspect = [1.0; 3];
        aspect[axis] = bad;
        let e = err(PackSpec { aspect, ..Default::default() });
        assert!(matches!(e, PackError::BadAspect { axis: a, .. } if a == axis), "{e}");
    }
    // 2D ignores aspect[2]
    assert!(generate(&PackSpec { n: 50, phi: 0.5, aspect: [1.0, 1.0, -1.0], dim: Dim::Two, ..Default::default() }).is_ok());
}

#[test]
fn box_too_small() {
    let e = err(PackSpec { n: 4, ..Default::default() });
    assert!(matches!(e, PackError::BoxTooSmall { .. }), "{e}");
    let e = err(PackSpec { n: 200, aspect: [1.0, 1.0, 0.01], ..Default::default() });
    assert!(matches!(e, PackError::BoxTooSmall { axis: 2, .. }), "{e}");
}

#[test]
fn unreachable_target_is_not_converged() {
    // monodisperse spheres jam near 0.645 under this protocol
    let spec = PackSpec { n: 40, phi: PHI_MAX_3D, species: parse_species("1:1").unwrap(), ..Default::default() };
    let e = err(spec);
    assert!(matches!(e, PackError::NotConverged { .. }), "{e}");
}

#[test]
fn species_strings() {
    let ok = parse_species("1:0.5,1.4:0.5").unwrap();
    assert_eq!(ok, vec![Species { radius: 1.0, volume_share: 0.5 }, Species { radius: 1.4, volume_share: 0.5 }]);
    assert_eq!(parse_species("  1 : 0.5 , 1.4:0.5 ").unwrap(), ok);
    assert_eq!(parse_species("2:1").unwrap(), vec![Species { radius: 2.0, volume_share: 1.0 }]);
    let syntax = |s: &str, want: usize| match parse_species(s) {
        Err(PackError::SpeciesSyntax { item, .. }) => assert_eq!(item, want, "{s}"),
        other => panic!("{s}: {other:?}"),
    };
    syntax("", 0);
    syntax("1:0.5,1.4", 1);
    syntax("a:0.5,1.4:0.5", 0);
    syntax("1:0.5,1.4:x", 1);
    syntax("1:0.5:3", 0);
    syntax("1:0.5,,1.4:0.5", 1);
    assert!(matches!(parse_species("1:0.5,1.4:0.6"), Err(PackError::SharesDoNotSum { .. })));
    assert!(matches!(parse_species("-1:0.5,1.4:0.5"), Err(PackError::BadRadius { index: 0, .. })));
    let msg = parse_species("1:0.5,1.4").unwrap_err().to_string();
    assert!(msg.contains("item 1") && msg.contains("radius:share"), "{msg}");
}
