//! The step loop shared by fresh and resumed runs: step, tell the attached outputs, adapt
//! the stiffness, and handle stop requests and numerical trouble.
//!
//! Each step runs from the current strain to the earliest of: the next due strain of any
//! output, the next change of the protocol and the target. A series row ends an interval
//! (also at a change of the protocol and at the end); after it the loop reports progress,
//! adapts the stiffness during `contact.adapt_strain`, and writes a checkpoint when one is
//! due or a stop was requested ([`crate::interrupt`]), returning
//! [`RunError::Interrupted`] after the latter. When a step or the final observation fails,
//! the outputs are left readable with the last good state ([`Output::on_trouble`]) and
//! [`RunError::Numerical`] is returned; likewise [`RunError::StiffnessCeiling`] when the
//! adaptation finds a spring at its ceiling still too soft.
//!
//! [`Output::on_trouble`]: crate::output::Output::on_trouble

use crate::adapt::adapt_stiffness;
use crate::output::checkpoints::Checkpoints;
use crate::output::series::Clock;
use crate::output::{final_state, Outputs, Span};
use crate::schedule::{reached, slack};
use crate::{Progress, RunError, RunSummary};
use oobleck::integrate::Simulation;
use oobleck_scene::Scene;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Run `sim` under `scene` over `span`, writing `outputs` and `checkpoints` into `dir`;
/// `progress` is called after every series row.
pub(crate) fn drive(
    mut sim: Simulation,
    scene: &Scene,
    span: Span,
    mut outputs: Outputs,
    mut checkpoints: Checkpoints,
    dir: &Path,
    mut progress: impl FnMut(Progress),
) -> Result<RunSummary, RunError> {
    let clock = Clock::start();
    let protocol = oobleck::protocol::Schedule::new(&scene.control_params());
    let mut output_seconds = 0.0;
    loop {
        let record_start_states = outputs.before_step(sim.strain());
        // under stress control with Brownian forces a step's shear rate can be negative (the
        // strain of a finite system fluctuates), so the strain may dip below the start
        let since = (sim.strain() - span.start).max(0.0);
        sim.set_drive(protocol.drive_at(since + slack(since)));
        let change = span.start + protocol.next_change(since + slack(since));
        let boundary = outputs.next_stop().min(span.target).min(change);
        sim.set_record_start_states(record_start_states);
        let step = match sim.step(boundary.max(sim.strain())) {
            Ok(r) => r,
            Err(source) => {
                return Err(stop_on_trouble(&sim, &mut outputs, dir, |strain, last_good| RunError::Numerical { source, strain, last_good }))
            }
        };
        let t_out = Instant::now();
        outputs.after_step(&sim, &step)?;
        let done = reached(sim.strain(), span.target) || (scene.time.time_max > 0.0 && sim.time() >= scene.time.time_max);
        let row = outputs.series.end_interval(&sim, done || reached(sim.strain(), change), &clock)?;
        output_seconds += t_out.elapsed().as_secs_f64();
        if let Some(row) = row {
            progress(Progress { strain: sim.strain() - span.start, target: scene.time.strain, steps: sim.steps(), eta_r: row.eta.total });
            if sim.strain() - span.start < scene.contact.adapt_strain {
                if let Err(ceiling) = adapt_stiffness(&mut sim, &scene.contact, row.max_overlap, row.max_stretch) {
                    return Err(stop_on_trouble(&sim, &mut outputs, dir, |strain, last_good| RunError::StiffnessCeiling {
                        ceiling,
                        strain,
                        last_good,
                    }));
                }
            }
            let interrupt = if done { None } else { crate::interrupt::requested() };
            let scheduled = checkpoints.due(sim.strain(), done);
            if scheduled || interrupt.is_some() {
                let t_out = Instant::now();
                let checkpoint = checkpoints.write(&mut sim, &outputs, scheduled)?;
                output_seconds += t_out.elapsed().as_secs_f64();
                if let Some(signal) = interrupt {
                    return Err(RunError::Interrupted { signal, strain: sim.strain(), checkpoint });
                }
            }
        }
        if done {
            break;
        }
    }
    let t_out = Instant::now();
    if outputs.due_at_end(sim.strain()) {
        if let Err(source) = sim.observe() {
            return Err(stop_on_trouble(&sim, &mut outputs, dir, |strain, last_good| RunError::Numerical { source, strain, last_good }));
        }
        outputs.at_end(&sim)?;
    }
    let mean_eta_r = outputs.series.mean_eta_r();
    outputs.finish(&sim)?;
    output_seconds += t_out.elapsed().as_secs_f64();
    let (matrix_nnz, factor_nnz) = sim.balance().matrix_stats();
    Ok(RunSummary {
        steps: sim.steps(),
        rejected: sim.rejected(),
        step_limits: *sim.step_limits(),
        strain: sim.strain(),
        wall_seconds: clock.wall_seconds(),
        cpu_seconds: clock.cpu_seconds(),
        rebuilds: sim.rebuilds(),
        times: sim.times(),
        mean_eta_r,
        matrix_nnz,
        factor_nnz,
        solves: sim.balance().stats(),
        output_seconds,
    })
}

/// Numerical trouble in a step or an observation, or a stiffness that cannot hold the
/// contacts: leave the outputs readable with the last good state (the current one); the
/// error to return, `trouble` of the state's strain and the last good state's path (an I/O
/// error if writing it fails).
fn stop_on_trouble(sim: &Simulation, outputs: &mut Outputs, dir: &Path, trouble: impl FnOnce(f64, PathBuf) -> RunError) -> RunError {
    match outputs.on_trouble(sim) {
        Ok(()) => trouble(sim.strain(), dir.join(final_state::LAST_GOOD)),
        Err(e) => RunError::Io(e),
    }
}
