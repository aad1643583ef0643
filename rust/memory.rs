//! Fallible allocation for buffers whose size comes from the caller's input.
//!
//! An infallible allocation that fails (`vec![0.0; n]` past the address space, say) aborts
//! the process, and from Python that is a SIGABRT that no `except` can catch. Every buffer
//! whose length grows with the input (frames, descriptions, frames x descriptions) is made
//! here instead: its size is computed with checked arithmetic first, then reserved with
//! `try_reserve_exact`, and a failure of either is [`Error::Allocation`] (Python's
//! `MemoryError`). Buffers of a fixed or configuration-bounded size stay ordinary.

use ndarray::Array2;

use crate::error::{Error, Result};

/// The bytes of `dims` elements of `T`, or [`Error::Allocation`] when the product does not
/// fit an allocation (`isize::MAX` bytes); `bytes` then holds the exact product, saturated
/// at `u128::MAX`.
///
/// # Errors
/// [`Error::Allocation`] naming `what`.
pub(crate) fn bytes_of<T>(what: &'static str, dims: &[usize]) -> Result<usize> {
    let wide = dims
        .iter()
        .fold(std::mem::size_of::<T>() as u128, |acc, &n| {
            acc.saturating_mul(n as u128)
        });
    match usize::try_from(wide) {
        Ok(bytes) if isize::try_from(bytes).is_ok() => Ok(bytes),
        _ => Err(Error::Allocation { what, bytes: wide }),
    }
}

/// The number of elements `dims` multiply to, checked as [`bytes_of`] checks their bytes.
fn elements<T>(what: &'static str, dims: &[usize]) -> Result<usize> {
    bytes_of::<T>(what, dims)?;
    dims.iter()
        .try_fold(1_usize, |acc, &n| acc.checked_mul(n))
        .ok_or(Error::Allocation {
            what,
            bytes: u128::MAX,
        })
}

/// An empty vector with room for `dims` elements (their product).
///
/// # Errors
/// [`Error::Allocation`] naming `what` when the size overflows or the memory is not there.
pub(crate) fn with_capacity<T>(what: &'static str, dims: &[usize]) -> Result<Vec<T>> {
    let len = elements::<T>(what, dims)?;
    let mut out = Vec::new();
    out.try_reserve_exact(len).map_err(|_| Error::Allocation {
        what,
        bytes: (len as u128).saturating_mul(std::mem::size_of::<T>() as u128),
    })?;
    Ok(out)
}

/// A vector of `dims` (their product) copies of `value`.
///
/// # Errors
/// As [`with_capacity`].
pub(crate) fn filled<T: Clone>(what: &'static str, dims: &[usize], value: T) -> Result<Vec<T>> {
    let len = elements::<T>(what, dims)?;
    let mut out = with_capacity(what, &[len])?;
    out.resize(len, value);
    Ok(out)
}

/// A `(rows, cols)` array of zeros.
///
/// # Errors
/// As [`with_capacity`].
pub(crate) fn zeros(what: &'static str, (rows, cols): (usize, usize)) -> Result<Array2<f64>> {
    let values = filled(what, &[rows, cols], 0.0)?;
    Array2::from_shape_vec((rows, cols), values).map_err(|_| Error::Allocation {
        what,
        bytes: (rows as u128) * (cols as u128) * 8,
    })
}

/// Appends `value`, growing `out` fallibly (amortised doubling, as `push` does).
///
/// # Errors
/// [`Error::Allocation`] naming `what` when the room for one more is not there.
pub(crate) fn push<T>(what: &'static str, out: &mut Vec<T>, value: T) -> Result<()> {
    if out.len() == out.capacity() {
        out.try_reserve(1).map_err(|_| Error::Allocation {
            what,
            bytes: (out.len() as u128 + 1) * std::mem::size_of::<T>() as u128,
        })?;
    }
    out.push(value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_computed_before_allocating() {
        assert_eq!(bytes_of::<f64>("x", &[3, 4]).unwrap(), 96);
        assert_eq!(bytes_of::<u8>("x", &[]).unwrap(), 1);
        let huge = bytes_of::<f64>("responses", &[usize::MAX / 2, 3]).unwrap_err();
        assert_eq!(
            huge,
            Error::Allocation {
                what: "responses",
                bytes: (usize::MAX / 2) as u128 * 24,
            }
        );
        // past isize::MAX bytes, even when the element count fits usize
        assert!(bytes_of::<f64>("x", &[usize::MAX / 8]).is_err());
        assert!(bytes_of::<f64>("x", &[usize::MAX, usize::MAX, usize::MAX]).is_err());
    }

    #[test]
    fn a_failed_allocation_is_an_error_not_an_abort() {
        // a size that fits isize::MAX but no machine: the reservation itself fails
        let e = filled("responses", &[1 << 39, 1 << 20], 0.0_f64).unwrap_err();
        assert!(matches!(
            e,
            Error::Allocation {
                what: "responses",
                ..
            }
        ));
        assert_eq!(
            e.to_string(),
            format!("responses: could not allocate {} bytes", 1_u128 << 62)
        );
        assert!(zeros("matrix", (1 << 31, 1 << 28)).is_err());
        assert!(with_capacity::<u64>("x", &[1 << 59]).is_err());
    }

    #[test]
    fn small_buffers_are_what_the_infallible_calls_give() {
        assert_eq!(filled("x", &[2, 3], 7_i64).unwrap(), vec![7; 6]);
        assert_eq!(zeros("x", (2, 3)).unwrap(), Array2::<f64>::zeros((2, 3)));
        let mut v = Vec::new();
        for k in 0..100 {
            push("x", &mut v, k).unwrap();
        }
        assert_eq!(v, (0..100).collect::<Vec<_>>());
        assert!(filled("x", &[0, usize::MAX], 0.0_f64).unwrap().is_empty());
    }
}
