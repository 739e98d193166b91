//! Assembly of the sparse resistance matrix and its Cholesky solve.
pub mod cg;
pub mod operator;
pub mod ordering;
pub mod pattern;
pub mod solver;
pub mod subdomain;
mod trisolve;
pub use operator::BlockOperator;
pub use pattern::BlockPattern;
pub use solver::{CholeskySolver, SingleStorage, SolveError};
pub use subdomain::SubdomainPreconditioner;
pub mod balance;
pub use balance::{BalanceError, BalanceModel, DeterministicParts, Drive, ForceBalance, PairState, SolveStats, Velocities};
