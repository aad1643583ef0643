//! A validated set of N descriptions (the paper's `P_i`, Eq. 4), as the kernels read them.

use ndarray::ArrayView2;

use crate::encoding::check_finite;
use crate::error::{Error, Result};

/// N descriptions of lengths `l_i >= 1`, all of dimension `d` (2 or 3), finite.
///
/// Each description is stored row-major (`l_i x d`) with its energy `sum ||P_i(j)||^2`
/// computed once.
#[derive(Debug, Clone, PartialEq)]
pub struct PrimitiveBank {
    n_dims: usize,
    coefs: Vec<Vec<f64>>,
    lengths: Vec<usize>,
    energies: Vec<f64>,
    scales: Vec<f64>,
}

impl PrimitiveBank {
    /// Validates and copies the descriptions.
    ///
    /// # Errors
    /// [`Error::Empty`] for an empty set or an empty description, [`Error::Shape`] when a
    /// description's `d` is not 2 or 3 or differs from the first one's, [`Error::NonFinite`]
    /// for NaN or infinite gradients.
    ///
    /// # Examples
    /// ```
    /// use ndarray::array;
    /// use primimit::response::PrimitiveBank;
    /// let up = array![[0.0, -1.0], [0.0, -1.0]];
    /// let right = array![[1.0, 0.0], [1.0, 0.0], [1.0, 0.0]];
    /// let bank = PrimitiveBank::new(&[up.view(), right.view()]).unwrap();
    /// assert_eq!(bank.lengths(), &[2, 3]);
    /// ```
    pub fn new(descriptions: &[ArrayView2<'_, f64>]) -> Result<Self> {
        let Some(first) = descriptions.first() else {
            return Err(Error::Empty {
                name: "primitives",
                expected: "at least one description",
            });
        };
        let n_dims = first.ncols();
        let mut bank = Self {
            n_dims,
            coefs: Vec::with_capacity(descriptions.len()),
            lengths: Vec::with_capacity(descriptions.len()),
            energies: Vec::with_capacity(descriptions.len()),
            scales: vec![1.0; descriptions.len()],
        };
        for description in descriptions {
            let (l, d) = description.dim();
            if l == 0 {
                return Err(Error::Empty {
                    name: "primitives",
                    expected: "descriptions of at least one gradient",
                });
            }
            if d != n_dims || !(2..=3).contains(&d) {
                return Err(Error::shape(
                    "primitives",
                    format!("descriptions of shape (l, {n_dims}) with n_dims 2 or 3"),
                    &[l, d],
                ));
            }
            check_finite("primitives", *description)?;
            let coefs: Vec<f64> = description.iter().copied().collect();
            bank.energies.push(coefs.iter().map(|c| c * c).sum());
            bank.coefs.push(coefs);
            bank.lengths.push(l);
        }
        Ok(bank)
    }

    /// Multiplies each description's response by a factor: `R_i(t) -> scales[i] * R_i(t)`.
    ///
    /// Calibrated modes divide each response by its own chance level this way, so
    /// descriptions of different lengths compete fairly; the paper's Eq. 5 is all ones.
    ///
    /// # Errors
    /// [`Error::Shape`] unless there is one scale per description, and
    /// [`Error::InvalidParameter`] unless every scale is finite and `> 0`.
    pub fn with_scales(mut self, scales: &[f64]) -> Result<Self> {
        if scales.len() != self.len() {
            return Err(Error::shape(
                "scales",
                format!("one scale per description ({})", self.len()),
                &[scales.len()],
            ));
        }
        if let Some(&bad) = scales.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            return Err(Error::InvalidParameter {
                name: "scales",
                expected: "finite numbers > 0",
                got: bad,
            });
        }
        self.scales = scales.to_vec();
        Ok(self)
    }

    /// The response factor of description `i` (1 unless [`Self::with_scales`] set it).
    #[must_use]
    pub fn scale(&self, i: usize) -> f64 {
        self.scales[i]
    }

    /// Number of descriptions N.
    #[must_use]
    pub fn len(&self) -> usize {
        self.lengths.len()
    }

    /// Always false: a bank holds at least one description.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.lengths.is_empty()
    }

    /// The dimension `d` shared by all descriptions.
    #[must_use]
    pub fn n_dims(&self) -> usize {
        self.n_dims
    }

    /// Description lengths `l_i` in gradients.
    #[must_use]
    pub fn lengths(&self) -> &[usize] {
        &self.lengths
    }

    /// The longest description.
    #[must_use]
    pub fn max_length(&self) -> usize {
        self.lengths.iter().copied().max().unwrap_or(0)
    }

    /// Gradient `j`, component `k` of description `i`.
    #[inline]
    pub(crate) fn coef(&self, i: usize, j: usize, k: usize) -> f64 {
        self.coefs[i][j * self.n_dims + k]
    }

    /// `sum_j ||P_i(j)||^2`.
    #[inline]
    pub(crate) fn energy(&self, i: usize) -> f64 {
        self.energies[i]
    }
}
