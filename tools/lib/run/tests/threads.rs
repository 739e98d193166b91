//! The thread count changes no bit: the same scenes run with 1, 2 and 3 worker threads
//! write the same series (but its timings), interactions and final state, compared to the bit (every
//! number's shortest round-trip text, so -0 and 0 differ). The scenes cover the parallel
//! paths: the direct factor (frictionless, N = 700: vectors long enough for the chunked
//! CG updates), a frictional one with rolling friction and the critical load, and the
//! subdomain preconditioner forced at N = 300 (five subdomains, with an overlap so that
//! shared particles sum several subdomains' solutions) in a frictional scene under stress
//! control, and the LF-DEM model, whose stress is split by source (extra right-hand sides).

mod common;

use oobleck_formats::read_interactions;
use oobleck_formats::{read_packing, read_series};
use oobleck_packing::PackSpec;
use oobleck_run::threads::with_threads;
use oobleck_scene::Scene;

/// Thread counts compared.
const THREADS: [usize; 3] = [1, 2, 3];

/// Everything a run wrote that its numbers are in, as text.
fn run_outputs(n: usize, phi: f64, settings: &[&str], threads: usize) -> String {
    let mut set: Vec<String> = settings.iter().map(|s| s.to_string()).collect();
    set.extend(["output.series_interval=0.001".to_string(), "output.frame_interval=0.002".to_string()]);
    let scene = Scene::from_toml("", &set, "<test scene>").unwrap();
    let spec = PackSpec { n, phi, seed: 7, ..PackSpec::default() };
    let (dir, packing, prov) = common::written_packing(&scene, &spec);
    let out = dir.path().join("run");
    let summary = with_threads(threads, || oobleck_run::run_shear(scene, packing, &prov, &out, None, |_| {})).unwrap().unwrap();
    assert!(summary.steps > 2, "{} steps", summary.steps);
    let mut series = read_series(&out.join("series.parquet")).unwrap();
    // the timings are the only columns that may differ
    for r in &mut series.rows {
        (r.wall_s, r.cpu_s) = (0.0, 0.0);
    }
    let interactions = read_interactions(&out.join("interactions.parquet")).unwrap();
    let fin = read_packing(&out.join("final.h5")).unwrap();
    format!(
        "series {:?}\ninteractions {:?}\nfinal {:?} {} {:?} {:?} {:?}\nsteps {} factorisations {} cg {}",
        series.rows,
        interactions.rows,
        fin.simbox,
        fin.strain,
        fin.particles.position,
        fin.particles.radius,
        fin.image,
        summary.steps,
        summary.solves.factorisations,
        summary.solves.cg_iterations
    )
}

/// The outputs of `threads[1..]` equal those of one thread.
fn same_bits_whatever_the_threads(n: usize, phi: f64, settings: &[&str]) {
    let one = run_outputs(n, phi, settings, THREADS[0]);
    for &t in &THREADS[1..] {
        let other = run_outputs(n, phi, settings, t);
        if other != one {
            let line = one.lines().zip(other.lines()).position(|(a, b)| a != b).unwrap_or(0);
            let (a, b) = (one.lines().nth(line).unwrap_or(""), other.lines().nth(line).unwrap_or(""));
            let at = a.bytes().zip(b.bytes()).position(|(x, y)| x != y).unwrap_or(0);
            let from = at.saturating_sub(200);
            panic!(
                "{t} threads differ from 1 thread ({settings:?}), first in output line {line} at byte {at}:\n1: ...{}\n{t}: ...{}",
                &a[from..(at + 100).min(a.len())],
                &b[from..(at + 100).min(b.len())]
            );
        }
    }
}

#[test]
fn frictionless_direct_factor() {
    same_bits_whatever_the_threads(700, 0.50, &["time.strain=0.004"]);
}

#[test]
fn frictional_with_rolling_and_critical_load() {
    same_bits_whatever_the_threads(
        300,
        0.52,
        &[
            "time.strain=0.003",
            "friction.mu=1",
            "friction.mu_r=0.1",
            "friction.critical_load=1",
            "control.units=\"critical-load\"",
            "contact.kn=2000",
        ],
    );
}

#[test]
fn subdomains_with_overlap_under_stress_control() {
    same_bits_whatever_the_threads(
        300,
        0.55,
        &[
            "time.strain=0.003",
            "solver.method=\"subdomains\"",
            "solver.subdomain_size=60",
            "solver.subdomain_overlap=1",
            "control.mode=\"stress\"",
            "control.units=\"critical-load\"",
            "control.stress=3",
            "friction.mu=1",
            "friction.critical_load=1",
            "contact.kn=2000",
        ],
    );
}

#[test]
fn lfdem_model_with_its_stress_split_by_source() {
    same_bits_whatever_the_threads(
        300,
        0.52,
        &[
            "time.strain=0.004",
            "hydro.lubrication=\"tangential\"",
            "contact.model=\"lfdem\"",
            "contact.kn=2000",
            "friction.mu=1",
            "friction.tau_t=0",
            "time.integrator=\"euler\"",
        ],
    );
}
