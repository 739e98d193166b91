//! # oobleck-geometry
//!
//! Where the particles are: the simulation cell and the particle set, shared by every
//! stage of the pipeline (packing, dynamics, analysis).
//!
//! - [`simbox`]: the periodic box, optionally a 2D monolayer, sheared by Lees-Edwards
//!   boundaries (minimum images under any offset);
//! - [`particles`]: positions, radii and species;
//! - [`neighbour`]: cell-list neighbour search under any Lees-Edwards offset.
//!
//! Conventions: x is the flow direction, y the gradient, z the vorticity; lengths are in
//! units of the smallest particle radius `a`.

pub mod neighbour;
pub mod particles;
pub mod simbox;

pub use simbox::{Dim, SimBox};

/// 3-vector of `f64` used for positions, velocities and forces.
pub type Vec3 = nalgebra::Vector3<f64>;
