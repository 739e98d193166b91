//! Shared helpers of the run crate's tests.

use oobleck_formats::{read_packing, PackingFile, Provenance};
use oobleck_packing::{generate, PackSpec};
use oobleck_scene::Scene;

/// A packing generated from `spec`, written to a temporary directory and read back as a
/// run reads its input, with a provenance holding `scene`; the directory (returned first)
/// lives as long as the caller keeps it, and runs write into it too.
pub fn written_packing(scene: &Scene, spec: &PackSpec) -> (tempfile::TempDir, PackingFile, Provenance) {
    let (simbox, particles, _) = generate(spec).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    let prov = Provenance::new("test", "0", scene.to_toml());
    oobleck_formats::write_packing(&pack, &simbox, &particles, &[], &prov).unwrap();
    let packing = read_packing(&pack).unwrap();
    (dir, packing, prov)
}
