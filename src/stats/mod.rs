//! Statistics for checking the paper's probability bounds against simulated frequencies.
//!
//! - [`clopper_pearson`]: exact binomial confidence intervals (closed forms at 0 and n hits);
//! - [`binomial_test`]: certified one-sided p-values P[Bin(n, b) ≤ k] for an exact bound b;
//! - [`betting`]: anytime-valid test supermartingales (betting) for conditional lower bounds
//!   under dependence, their confidence sequences and power;
//! - [`holm`]: Holm's step-down family-wise error control;
//! - [`summary`]: mean, standard deviation, quantiles and a t-interval for consensus times.
pub mod betting;
pub mod binomial_test;
pub mod clopper_pearson;
pub mod holm;
pub mod summary;

pub use betting::{betting_power, binomial_power, BettingEvidence, EProcess, Power};
pub use binomial_test::{lower_tail_pvalue, trials_to_refute, PValue};
pub use clopper_pearson::{clopper_pearson, ConfidenceInterval};
pub use holm::holm_reject;
pub use summary::Summary;

/// Default family-wise significance level of `jamcheck check`.
pub const DEFAULT_ALPHA: f64 = 1e-3;
