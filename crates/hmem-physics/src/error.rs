//! Errors in the description of a material.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum PhysicsError {
    #[error("branch {index}: fraction must be in [0, 1], got {value}")]
    Fraction { index: usize, value: f64 },
    #[error("branch fractions sum to {sum}, more than 1 (the spring would have negative modulus)")]
    FractionSum { sum: f64 },
    #[error("branch {index}: relaxation time must be positive and finite, got {value}")]
    RelaxationTime { index: usize, value: f64 },
}
