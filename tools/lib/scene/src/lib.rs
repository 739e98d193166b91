//! # oobleck-scene
//!
//! The scene of a shear run: which physics it switches on, how it is stepped and what it
//! writes, read from a TOML file with `--set section.key=value` overrides and validated
//! before anything runs. The physics (`oobleck`) does not know the scene: a scene is turned
//! into the physics' own parameters here, once ([`Scene::sim_params`], [`Scene::control_params`]).
//!
//! - [`Scene`] and its sections: the serde scene, its parsing ([`Scene::from_toml`]) and
//!   validation ([`Scene::validate`], [`Scene::check_one_body_at`]);
//! - [`settings`]: every key with its meaning, unit, range and choices, stated once (the
//!   source of `--print-scene`, the range checks and `docs/scene.md`);
//! - [`suggest`]: the nearest valid names for unknown keys, sections and values;
//! - the conversion of a scene into the physics parameters ([`Scene::sim_params`]: the forces, the
//!   solver and the step rules; [`Scene::control_params`]: what the run imposes over its course;
//!   [`Scene::thermal_energy`]: kT in the scene's unit system);
//! - [`lfdem_params`]: parameter files of the C++ LF-DEM code translated into scenes.

pub mod lfdem_params;
mod physics;
mod scene;
pub mod settings;
pub mod suggest;

pub use scene::{
    BrownianScene, ContactScene, ControlScene, HydroScene, NeighbourScene, OutputScene, RepulsionScene, Scene, SceneError, TimeScene,
    STIFFNESS_MAX,
};
