//! # oobleck
//!
//! Lubrication-flow discrete-element simulation ("LF-DEM") of dense suspensions of
//! spheres in simple shear. Overdamped spheres: hydrodynamic, contact and surface
//! forces balance at every instant, `F_H + F_C = 0` (`F_H + F_C + F_B = 0` with Brownian
//! forces).
//!
//! Conventions used everywhere: x is the flow direction, y the gradient, z the
//! vorticity; the imposed flow is `U_inf = gamma_dot * y * e_x`. Lengths are in
//! units of the smallest particle radius `a`; in rate control forces are in units
//! of `F0 = 6 pi eta0 a^2 gamma_dot`, times in `1/gamma_dot`.
//!
//! Every module takes its own parameters as plain data, with their defaults beside them
//! (`LubricationParams`, `OneBodyParams`, `ContactParams`, `ModelParams`, `StepParams`,
//! `ControlParams`; [`SimParams`] gathers what a [`integrate::Simulation`] is set up from),
//! and the physical choices are enums of the module they configure, with the serde names
//! a scene uses. The physics reads no files and no process state: the scene and its
//! conversion into these parameters are in `oobleck-scene`; the box, the particles and the
//! neighbour search in `oobleck-geometry`; the files in `oobleck-formats`; the run loop,
//! checkpoints, stop requests and the fault read from the environment in `oobleck-run`.
//! Modules mirror the physics:
//! - [`lubrication`]: two-sphere near-field resistance functions and pair blocks, the
//!   level kept and the regularisation of the gap;
//! - [`onebody`]: isolated-sphere drag and the Einstein stresslet, and their scaled models;
//! - [`contact`]: contact springs and dashpots, cohesion, sliding and rolling friction;
//! - [`repulsion`]: electrostatic double-layer repulsion;
//! - [`brownian`]: Brownian forces (thermal noise through the Cholesky factor, midpoint drift);
//! - [`assembly`]: the sparse resistance matrix, its Cholesky solve, the force balance and
//!   the parameters of its model and solver;
//! - [`flow`]: the imposed linear flow (simple shear, planar extension) and its rheological functions;
//! - [`integrate`]: time stepping in the deforming periodic box and its step rules;
//! - [`calibration`]: the calibrated step and CG tolerances of each class of contact law;
//! - [`step_limit`]: which step rule set each step, counted over a run;
//! - [`stress`]: stresslets and rheological functions;
//! - [`protocol`]: what a run imposes over its course (rate or stress, steps, reversal);
//! - [`fault`]: deliberate numerical faults, for tests of the failure path;
//! - [`par`]: the rules of the parallel loops, which change no bit whatever the thread count.

pub mod assembly;
pub mod brownian;
pub mod calibration;
pub mod contact;
pub mod fault;
pub mod flow;
pub mod integrate;
pub mod lubrication;
pub mod onebody;
pub mod par;
pub mod protocol;
pub mod repulsion;
pub mod step_limit;
pub mod stress;

pub use integrate::SimParams;
