//! The core error type. Every fallible public function of the crate returns [`Result`].
//!
//! One variant per kind of failure, each carrying what a good message needs. The Python
//! binding maps each variant to one exception class in `rust/py/errors.rs` with an exhaustive
//! match, so adding a variant forces a decision there.

use std::fmt;

/// A shape as it appears in messages, e.g. `(120, 2)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Shape(pub Vec<usize>);

impl fmt::Display for Shape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "(")?;
        for (i, n) in self.0.iter().enumerate() {
            if i > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{n}")?;
        }
        if self.0.len() == 1 {
            write!(f, ",")?;
        }
        write!(f, ")")
    }
}

/// Every way a core call can fail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// An array has the wrong shape.
    #[error("{name}: expected {expected}, got shape {got}")]
    Shape {
        /// The parameter, as the public API names it.
        name: &'static str,
        /// What was expected, in words.
        expected: String,
        /// The shape received.
        got: Shape,
    },
    /// An input that must not be empty is empty.
    #[error("{name}: expected {expected}, got an empty input")]
    Empty {
        /// The parameter.
        name: &'static str,
        /// What was expected, in words.
        expected: &'static str,
    },
    /// A parameter is outside its valid range.
    #[error("{name}: expected {expected}, got {got}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// The valid range, in words.
        expected: &'static str,
        /// The value received.
        got: f64,
    },
    /// An array holds NaN or infinity where finite values are required.
    #[error("{name}: expected finite values, got {value} at frame {frame}")]
    NonFinite {
        /// The parameter.
        name: &'static str,
        /// The first frame (row) holding a non-finite value.
        frame: usize,
        /// The offending value.
        value: f64,
    },
    /// A buffer whose size follows from the input does not fit in memory: its size
    /// overflows an allocation, or the allocator refused it (`rust/memory.rs`).
    #[error("{what}: could not allocate {bytes} bytes")]
    Allocation {
        /// The buffer, in words (`"response matrix (descriptions x frames)"`).
        what: &'static str,
        /// The bytes it needed (saturated at `u128::MAX` when even that overflows).
        bytes: u128,
    },
    /// The caller asked a running call to stop (`interrupt::Stop`).
    #[error("interrupted")]
    Interrupted,
    /// The physics simulation produced a non-finite or runaway state.
    #[error("simulation diverged at t = {time_s:.4} s in joint {joint}: {detail}")]
    SimulationDiverged {
        /// Simulated time of the failing step, seconds.
        time_s: f64,
        /// The joint whose state went bad.
        joint: String,
        /// What was observed.
        detail: String,
    },
}

/// The crate's result alias.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// A shape error for `name`.
    pub(crate) fn shape(name: &'static str, expected: impl Into<String>, got: &[usize]) -> Self {
        Error::Shape {
            name,
            expected: expected.into(),
            got: Shape(got.to_vec()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_parameter_first() {
        let e = Error::shape("trajectory", "n_dims 2 or 3", &[5, 4]);
        assert_eq!(
            e.to_string(),
            "trajectory: expected n_dims 2 or 3, got shape (5, 4)"
        );
        let e = Error::NonFinite {
            name: "trajectory",
            frame: 3,
            value: f64::NAN,
        };
        assert_eq!(
            e.to_string(),
            "trajectory: expected finite values, got NaN at frame 3"
        );
        assert_eq!(Shape(vec![7]).to_string(), "(7,)");
    }
}
