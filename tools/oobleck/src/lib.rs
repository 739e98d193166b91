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
//! The box, the particles and the neighbour search are in `oobleck-geometry`; the files
//! (H5MD packings and frames, Parquet tables, provenance, schemas, units) in `oobleck-formats`;
//! the run loop, checkpoints and stop requests in `oobleck-run`.
//! Modules mirror the physics:
//! - [`lubrication`]: two-sphere near-field resistance functions and pair blocks;
//! - [`onebody`]: isolated-sphere drag and the Einstein stresslet;
//! - [`contact`]: contact springs and dashpots, cohesion, sliding and rolling friction;
//! - [`repulsion`]: electrostatic double-layer repulsion;
//! - [`brownian`]: Brownian forces (thermal noise through the Cholesky factor, midpoint drift);
//! - [`assembly`]: the sparse resistance matrix, its Cholesky solve, the force balance;
//! - [`integrate`]: time stepping under Lees-Edwards shear;
//! - [`stress`]: stresslets and rheological functions;
//! - [`protocol`]: what a run imposes over its course (steps, reversal);
//! - [`scene`]: the run configuration ([`scene_suggest`]: nearest names for unknown keys);
//! - [`lfdem_params`]: parameter files of the C++ LF-DEM code translated into scenes;
//! - [`fault`]: deliberate numerical faults, for tests of the failure path.

pub mod assembly;
pub mod brownian;
pub mod contact;
pub mod fault;
pub mod integrate;
pub mod lubrication;
pub mod onebody;
pub mod protocol;
pub mod repulsion;
pub mod stress;

pub use integrate::SimParams;
