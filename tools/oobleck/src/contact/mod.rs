//! Contact forces between touching spheres: normal springs and dashpots, cohesion,
//! tangential (sliding) and rolling friction with their history.
//!
//! The model is that of the LF-DEM papers (Mari, Seto, Morris & Denn, J. Rheol. 58,
//! 1693 (2014), eqs. 8-10; Seto, Mari, Morris & Denn, PRL 111, 218301 (2013) for the
//! critical load), with rolling friction after Luding (Granular Matter 10, 235 (2008)):
//! - [`normal`]: the normal spring `kn delta` and dashpot;
//! - [`geometry`]: the contact point, lever arms and reduced radius of a pair;
//! - [`kinematics`]: the sliding and rolling velocities the springs integrate;
//! - [`history`]: the stretched springs carried from step to step, kept in the tangent
//!   plane as the pair turns, and the Coulomb limits that make a contact slide;
//! - [`params`]: the contact model and the parameters of springs, dashpots, cohesion and friction;
//! - [`law`]: the law resolved from them, and the evaluation of a contact's forces;
//! - [`lfdem`]: the in-contact dashpot of the C++ LF-DEM code (the `lfdem` model).
//!
//! Only contacts with friction or cohesion keep a history; frictionless contacts are a
//! function of the overlap alone.

pub mod geometry;
pub mod history;
pub mod kinematics;
pub mod law;
pub mod lfdem;
pub mod normal;
pub mod params;

pub use geometry::ContactGeometry;
pub use history::{ContactHistory, ContactState};
pub use law::{ContactForce, ContactLaw, Friction};
pub use lfdem::LfdemDashpot;
pub use normal::{spring_force_on_q, DASHPOT_KN_TAU_FACTOR};
pub use params::{ContactModel, ContactParams, FrictionParams};
