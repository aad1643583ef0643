//! The descriptions a segment is matched against: N gradient sequences of lengths
//! `l_i >= 1`, all of dimension `d` (2 or 3), finite, stored end to end in one row-major
//! `(sum l_i, d)` buffer (the form the binding receives them in: one array, not N).

use ndarray::ArrayView2;

use crate::error::{Error, Result};

/// N validated descriptions, owned.
#[derive(Debug, Clone, PartialEq)]
pub struct Descriptions {
    n_dims: usize,
    /// Row-major gradients of all descriptions, end to end.
    gradients: Vec<f64>,
    /// Description `i` is rows `starts[i] .. starts[i + 1]`.
    starts: Vec<usize>,
}

impl Descriptions {
    /// Validates and copies `gradients` of shape `(sum l_i, d)`, description `i` being the
    /// `lengths[i]` rows after those of descriptions `0 .. i`.
    ///
    /// # Errors
    /// [`Error::Empty`] naming `primitives` for no description, [`Error::Shape`] for `d`
    /// not 2 or 3 (naming `primitives`) or for lengths that are not all `>= 1` or do not
    /// sum to the rows (naming `lengths`), [`Error::NonFinite`] for NaN or infinity (the
    /// frame is the row of `gradients`).
    ///
    /// # Examples
    /// ```
    /// use ndarray::array;
    /// use primimit::matching::Descriptions;
    /// let gradients = array![[1.0, 0.0], [1.0, 0.0], [0.0, -1.0]];
    /// let set = Descriptions::new(gradients.view(), &[2, 1]).unwrap();
    /// assert_eq!((set.len(), set.n_dims()), (2, 2));
    /// ```
    pub fn new(gradients: ArrayView2<'_, f64>, lengths: &[usize]) -> Result<Self> {
        let (rows, n_dims) = gradients.dim();
        let values = match gradients.as_slice() {
            Some(rows) => rows.to_vec(), // the usual case: one copy, no index arithmetic
            None => gradients.as_standard_layout().iter().copied().collect(),
        };
        Self::from_rows(rows, n_dims, values, lengths)
    }

    /// [`Self::new`] on `rows x n_dims` row-major values already copied.
    fn from_rows(rows: usize, n_dims: usize, values: Vec<f64>, lengths: &[usize]) -> Result<Self> {
        if lengths.is_empty() {
            return Err(Error::Empty {
                name: "primitives",
                expected: "at least one description",
            });
        }
        if !(2..=3).contains(&n_dims) {
            return Err(Error::shape(
                "primitives",
                "descriptions of shape (l, n_dims) with n_dims 2 or 3",
                &[rows, n_dims],
            ));
        }
        let mut starts = Vec::with_capacity(lengths.len() + 1);
        starts.push(0);
        for &l in lengths {
            let start = starts[starts.len() - 1]; // <= rows
            if l == 0 || l > rows - start {
                return Err(Self::wrong_lengths(rows, lengths.len()));
            }
            starts.push(start + l);
        }
        if starts[lengths.len()] != rows {
            return Err(Self::wrong_lengths(rows, lengths.len()));
        }
        if let Some(at) = values.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                name: "primitives",
                frame: at / n_dims,
                value: values[at],
            });
        }
        Ok(Self {
            n_dims,
            gradients: values,
            starts,
        })
    }

    /// Validates and copies separate `(l_i, d)` descriptions.
    ///
    /// # Errors
    /// As [`Self::new`], all naming `primitives`: [`Error::Empty`] also for a description
    /// of no gradient, [`Error::Shape`] also for one whose `d` differs from the first's.
    pub fn from_views(descriptions: &[ArrayView2<'_, f64>]) -> Result<Self> {
        if descriptions.iter().any(|v| v.nrows() == 0) {
            return Err(Error::Empty {
                name: "primitives",
                expected: "descriptions of at least one gradient",
            });
        }
        let n_dims = descriptions.first().map_or(2, ArrayView2::ncols);
        if let Some(bad) = descriptions.iter().find(|v| v.ncols() != n_dims) {
            return Err(Error::shape(
                "primitives",
                format!("descriptions of shape (l, {n_dims}) with n_dims 2 or 3"),
                &[bad.nrows(), bad.ncols()],
            ));
        }
        let lengths: Vec<usize> = descriptions.iter().map(ArrayView2::nrows).collect();
        let rows = lengths.iter().sum::<usize>();
        let mut all = Vec::with_capacity(rows * n_dims);
        for view in descriptions {
            match view.as_slice() {
                Some(rows) => all.extend_from_slice(rows),
                None => all.extend(view.iter().copied()), // iterates in logical order
            }
        }
        Self::from_rows(rows, n_dims, all, &lengths)
    }

    fn wrong_lengths(rows: usize, n: usize) -> Error {
        Error::shape(
            "lengths",
            format!("description lengths >= 1 summing to the {rows} rows of the gradients"),
            &[n],
        )
    }

    /// Number of descriptions N.
    #[must_use]
    pub fn len(&self) -> usize {
        self.starts.len() - 1
    }

    /// Always false: there is at least one description.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The dimension `d` shared by all descriptions.
    #[must_use]
    pub fn n_dims(&self) -> usize {
        self.n_dims
    }

    /// Description `i`'s gradients, row-major `l_i x d`.
    pub(crate) fn gradients(&self, i: usize) -> &[f64] {
        &self.gradients[self.starts[i] * self.n_dims..self.starts[i + 1] * self.n_dims]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn lengths_must_cover_the_rows_exactly() {
        let g = array![[1.0, 0.0], [1.0, 0.0], [0.0, -1.0]];
        let set = Descriptions::new(g.view(), &[1, 2]).unwrap();
        assert_eq!(set.gradients(1), &[1.0, 0.0, 0.0, -1.0]);
        for lengths in [&[1, 1][..], &[3, 1], &[0, 3], &[4], &[usize::MAX, 3]] {
            let e = Descriptions::new(g.view(), lengths).unwrap_err();
            assert!(
                matches!(
                    e,
                    Error::Shape {
                        name: "lengths",
                        ..
                    }
                ),
                "{lengths:?}: {e}"
            );
        }
        let e = Descriptions::new(g.view(), &[]).unwrap_err();
        assert!(matches!(
            e,
            Error::Empty {
                name: "primitives",
                ..
            }
        ));
        let e = Descriptions::from_views(&[]).unwrap_err();
        assert!(matches!(
            e,
            Error::Empty {
                name: "primitives",
                ..
            }
        ));
    }

    #[test]
    fn dimensions_and_values_are_checked() {
        let four = ndarray::Array2::<f64>::zeros((2, 4));
        let e = Descriptions::new(four.view(), &[2]).unwrap_err();
        assert!(matches!(
            e,
            Error::Shape {
                name: "primitives",
                ..
            }
        ));
        let (a, b) = (array![[1.0, 0.0]], array![[1.0, 0.0, 0.0]]);
        let e = Descriptions::from_views(&[a.view(), b.view()]).unwrap_err();
        assert!(e.to_string().contains("(l, 2)"), "{e}");
        let nan = array![[1.0, 0.0], [f64::NAN, 0.0]];
        let e = Descriptions::new(nan.view(), &[2]).unwrap_err();
        assert!(matches!(e, Error::NonFinite { frame: 1, .. }));
        let t = array![[1.0, 2.0], [3.0, 4.0]].reversed_axes(); // column-major input
        let set = Descriptions::from_views(&[t.view()]).unwrap();
        assert_eq!(set.gradients(0), &[1.0, 3.0, 2.0, 4.0]);
    }
}
