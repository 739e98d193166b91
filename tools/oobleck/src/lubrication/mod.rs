//! Two-sphere lubrication: near-field resistance scalars and pair resistance blocks.
//!
//! - near-field scalars (module `scalars`, re-exported here): singular (`1/xi`) and
//!   logarithmic (`ln 1/xi`) near-field terms of the two-sphere resistance scalar functions
//!   `X^A, Y^A, Y^B, Y^C, X^G, Y^G, Y^H, X^M, Y^M`
//!   for unequal spheres (Jeffrey & Onishi 1984; Jeffrey 1992; Townsend 2023), in the
//!   a1-normalisation of the reference table `data/reference/two_sphere_resistance_scalars.txt`:
//!   [`NearFieldCoefficients`], [`PairScalars`]. The relations giving the
//!   21 and 22 functions are documented there and in `docs/lubrication.md`;
//! - the parameters (module `params`, re-exported here): the level of the expansion kept
//!   ([`Lubrication`]), the regularisation of the gap ([`Regularisation`]) and the range
//!   ([`LubricationParams`]).

mod params;
mod scalars;
pub use params::{Lubrication, LubricationParams, Regularisation};
pub use scalars::*;

pub mod pair;
pub mod tensors;
pub use pair::{PairBlocks, PairCouplings, PairResistance, PairView, StrainForces, StressletConvention};
