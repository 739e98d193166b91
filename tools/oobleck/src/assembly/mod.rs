//! Assembly of the sparse resistance matrix and its Cholesky solve.
pub mod ordering;
pub mod pattern;
pub mod solver;
pub use pattern::BlockPattern;
pub use solver::{CholeskySolver, SolveError};
pub mod balance;
pub use balance::{BalanceError, BalanceModel, DeterministicParts, Drive, ForceBalance, PairState, SolveStats, Velocities};
