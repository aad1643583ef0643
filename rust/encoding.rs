//! Unit gradients of a trajectory: Eq. 1 (and Eq. 4 for descriptions) of the paper.
//!
//! `E(t) = (M(t+1) - M(t)) / ||M(t+1) - M(t)||` for `t = 0 .. T-2`. A step whose length is
//! zero or below `min_step` becomes the zero vector, meaning "no motion"; the result is never
//! NaN. Units cancel: gradients are dimensionless, whatever the trajectory's units.
//!
//! [`GradientStream`] stores the gradients component-major (one contiguous `Vec` per
//! dimension), the layout the response kernels read: consecutive window starts are
//! consecutive memory.

use ndarray::{Array2, ArrayView2, Axis};

use crate::error::{Error, Result};
use crate::{memory, parallel};

/// Checks a `(n_frames, n_dims)` trajectory: `n_dims` 2 or 3, at least two frames, finite.
///
/// # Errors
/// [`Error::Shape`] for a wrong `n_dims` or fewer than two frames, [`Error::NonFinite`]
/// naming the first frame holding NaN or infinity.
pub fn check_trajectory(name: &'static str, trajectory: ArrayView2<'_, f64>) -> Result<()> {
    let (n_frames, n_dims) = trajectory.dim();
    if !(2..=3).contains(&n_dims) {
        return Err(Error::shape(
            name,
            "shape (n_frames, n_dims) with n_dims 2 or 3",
            &[n_frames, n_dims],
        ));
    }
    if n_frames < 2 {
        return Err(Error::shape(name, "at least 2 frames", &[n_frames, n_dims]));
    }
    check_finite(name, trajectory)
}

/// Fails with [`Error::NonFinite`] at the first row of `array` holding NaN or infinity.
///
/// # Errors
/// [`Error::NonFinite`] naming the frame (row) and the value.
pub fn check_finite(name: &'static str, array: ArrayView2<'_, f64>) -> Result<()> {
    for (frame, row) in array.axis_iter(Axis(0)).enumerate() {
        if let Some(&value) = row.iter().find(|v| !v.is_finite()) {
            return Err(Error::NonFinite { name, frame, value });
        }
    }
    Ok(())
}

/// Checks `min_step`: finite and `>= 0`.
///
/// # Errors
/// [`Error::InvalidParameter`] otherwise.
pub fn check_min_step(min_step: f64) -> Result<()> {
    if min_step.is_finite() && min_step >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "min_step",
            expected: "a finite number >= 0",
            got: min_step,
        })
    }
}

/// The unit gradient of the step from `from` to `to`, written into `out` (same length).
///
/// Zero when the step's length is zero or below `min_step`. Any finite positions give a
/// finite answer: where the plain length under- or overflows (steps under about 1e-150, or
/// coordinates near the largest float, whose difference is infinite) the step is halved
/// and scaled by its largest component first, so the direction survives.
#[inline]
fn unit_step(from: &[f64], to: &[f64], min_step: f64, out: &mut [f64]) {
    /// Below this length the squares may have lost bits to underflow.
    const TINY: f64 = 1e-150;
    let mut norm = 0.0;
    for ((o, a), b) in out.iter_mut().zip(from).zip(to) {
        *o = b - a;
        norm += *o * *o;
    }
    let norm = norm.sqrt();
    if norm.is_finite() && norm > TINY {
        if norm >= min_step {
            for o in out.iter_mut() {
                *o /= norm;
            }
        } else {
            out.fill(0.0);
        }
        return;
    }
    for ((o, a), b) in out.iter_mut().zip(from).zip(to) {
        *o = 0.5 * b - 0.5 * a; // never overflows for finite positions
    }
    let largest = out.iter().fold(0.0_f64, |m, o| m.max(o.abs()));
    if largest == 0.0 {
        out.fill(0.0);
        return;
    }
    for o in out.iter_mut() {
        *o /= largest;
    }
    let scaled = out.iter().map(|o| o * o).sum::<f64>().sqrt();
    // the step's length is 2 * largest * scaled, compared without forming it
    if largest * scaled >= 0.5 * min_step {
        for o in out.iter_mut() {
            *o /= scaled;
        }
    } else {
        out.fill(0.0);
    }
}

/// Unit gradients of a `(T, d)` trajectory: an array of shape `(T - 1, d)`.
///
/// # Errors
/// As [`check_trajectory`] and [`check_min_step`].
///
/// # Examples
/// ```
/// use ndarray::array;
/// let path = array![[0.0, 0.0], [3.0, 4.0], [3.0, 4.0], [3.0, 2.0]];
/// let e = primimit::encoding::encode(path.view(), 0.0).unwrap();
/// assert_eq!(e, array![[0.6, 0.8], [0.0, 0.0], [0.0, -1.0]]);
/// ```
pub fn encode(trajectory: ArrayView2<'_, f64>, min_step: f64) -> Result<Array2<f64>> {
    GradientStream::encode(trajectory, min_step).map(|stream| stream.to_array())
}

/// One chunk of an encoding: its first frame, its part of each component, its energies.
type Chunk<'a> = (usize, Vec<&'a mut [f64]>, &'a mut [f64]);

/// Unit gradients of one end-point stream, `n_frames - 1` of them, component-major.
#[derive(Debug, Clone, PartialEq)]
pub struct GradientStream {
    pub(crate) comps: Vec<Vec<f64>>,
    /// `||E(t)||^2` per gradient (1 or 0 for encoded streams).
    pub(crate) energy: Vec<f64>,
}

impl GradientStream {
    /// Encodes a `(T, d)` trajectory (Eq. 1) straight into the kernel layout, without an
    /// intermediate `(T - 1, d)` array.
    ///
    /// # Errors
    /// As [`encode`].
    pub fn encode(trajectory: ArrayView2<'_, f64>, min_step: f64) -> Result<Self> {
        Self::encode_on(trajectory, min_step, 1)
    }

    /// As [`Self::encode`], on `threads` threads (0: every core). The result does not depend
    /// on the thread count: every gradient is computed the same way, only where differs.
    ///
    /// # Errors
    /// As [`encode`].
    pub fn encode_on(
        trajectory: ArrayView2<'_, f64>,
        min_step: f64,
        threads: usize,
    ) -> Result<Self> {
        let (n_frames, n_dims) = trajectory.dim();
        if !(2..=3).contains(&n_dims) || n_frames < 2 {
            check_trajectory("trajectory", trajectory)?; // names the shape problem
        }
        check_min_step(min_step)?;
        // One contiguous row-major pass (a strided view is copied once into that layout).
        let rows = trajectory.as_standard_layout();
        let data = rows.as_slice().unwrap_or(&[]);
        if data.len() != n_frames * n_dims {
            // unreachable: a standard-layout array is one contiguous slice
            return Err(Error::shape(
                "trajectory",
                "a contiguous array",
                &[n_frames, n_dims],
            ));
        }
        if let Some(at) = data.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                name: "trajectory",
                frame: at / n_dims,
                value: data[at],
            });
        }
        if n_dims == 2 {
            Self::encode_rows::<2>(data, min_step, threads)
        } else {
            Self::encode_rows::<3>(data, min_step, threads)
        }
    }

    /// Eq. 1 over row-major positions of `D` coordinates (finite, at least two rows), in
    /// chunks of frames spread over `threads`; the stream's `(D + 1) n` values are
    /// allocated fallibly.
    fn encode_rows<const D: usize>(data: &[f64], min_step: f64, threads: usize) -> Result<Self> {
        const CHUNK: usize = 1 << 16;
        let n = data.len() / D - 1;
        let what = "gradient stream (one gradient per frame)";
        let mut comps: Vec<Vec<f64>> = (0..D)
            .map(|_| memory::filled(what, &[n], 0.0))
            .collect::<Result<_>>()?;
        let mut energy = memory::filled(what, &[n], 0.0)?;
        {
            let mut columns: Vec<_> = comps.iter_mut().map(|c| c.chunks_mut(CHUNK)).collect();
            let tasks: Vec<Chunk<'_>> = energy
                .chunks_mut(CHUNK)
                .enumerate()
                .map(|(b, e)| {
                    let parts = columns.iter_mut().filter_map(Iterator::next).collect();
                    (b * CHUNK, parts, e)
                })
                .collect();
            parallel::for_each(threads, tasks, |(start, mut parts, energy)| {
                let mut unit = [0.0; D];
                for (u, e) in energy.iter_mut().enumerate() {
                    let at = (start + u) * D;
                    unit_step(
                        &data[at..at + D],
                        &data[at + D..at + 2 * D],
                        min_step,
                        &mut unit,
                    );
                    let mut sum = 0.0;
                    for (part, &x) in parts.iter_mut().zip(&unit) {
                        part[u] = x;
                        sum += x * x;
                    }
                    *e = sum;
                }
            });
        }
        Ok(Self { comps, energy })
    }

    /// Wraps already computed gradients of shape `(n, d)`, `n >= 1`, `d` 2 or 3, finite.
    ///
    /// # Errors
    /// [`Error::Shape`] or [`Error::NonFinite`] naming `gradients`.
    pub fn from_gradients(gradients: ArrayView2<'_, f64>) -> Result<Self> {
        let (n, n_dims) = gradients.dim();
        if n == 0 || !(2..=3).contains(&n_dims) {
            return Err(Error::shape(
                "gradients",
                "shape (n, n_dims) with n >= 1 and n_dims 2 or 3",
                &[n, n_dims],
            ));
        }
        check_finite("gradients", gradients)?;
        let comps: Vec<Vec<f64>> = (0..n_dims).map(|k| gradients.column(k).to_vec()).collect();
        let energy = (0..n)
            .map(|t| comps.iter().map(|c| c[t] * c[t]).sum())
            .collect();
        Ok(Self { comps, energy })
    }

    /// Number of gradients `n` (the trajectory's frames minus one).
    #[must_use]
    pub fn len(&self) -> usize {
        self.energy.len()
    }

    /// Always false: a stream holds at least one gradient.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.energy.is_empty()
    }

    /// Number of dimensions `d`.
    #[must_use]
    pub fn n_dims(&self) -> usize {
        self.comps.len()
    }

    /// The gradients as a `(n, d)` array.
    #[must_use]
    pub fn to_array(&self) -> Array2<f64> {
        Array2::from_shape_fn((self.len(), self.n_dims()), |(t, k)| self.comps[k][t])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use ndarray::array;

    #[test]
    fn gradients_are_unit_or_zero() {
        let path = array![
            [0.0, 0.0, 0.0],
            [1.0, 2.0, 2.0],
            [1.0, 2.0, 2.0],
            [1.0, 2.0, 2.5]
        ];
        let e = encode(path.view(), 0.0).unwrap();
        assert_relative_eq!(e[[0, 0]], 1.0 / 3.0, epsilon = 1e-15);
        assert_eq!(e.row(1).to_vec(), vec![0.0, 0.0, 0.0]);
        assert_eq!(e.row(2).to_vec(), vec![0.0, 0.0, 1.0]);
    }

    #[test]
    fn short_steps_below_min_step_are_still() {
        let path = array![[0.0, 0.0], [0.1, 0.0], [2.0, 0.0]];
        let e = encode(path.view(), 0.5).unwrap();
        assert_eq!(e, array![[0.0, 0.0], [1.0, 0.0]]);
    }

    #[test]
    fn any_finite_positions_give_finite_directions() {
        let max = f64::MAX;
        let path = array![[max, 0.0], [-max, 0.0], [-max, 1e-300], [-max, 1e-300]];
        let e = encode(path.view(), 0.0).unwrap();
        assert_eq!(e, array![[-1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]);
        // the same path at every scale has the same directions
        let unit = array![[0.0, 0.0], [3.0, 4.0], [3.0, 4.0], [3.0, 2.0]];
        let expected = encode(unit.view(), 0.0).unwrap();
        for scale in [1e-300, 1e-200, 1e-160, 1e160, 1e300] {
            let e = encode((&unit * scale).view(), 0.0).unwrap();
            for (got, want) in e.iter().zip(&expected) {
                assert_relative_eq!(*got, *want, epsilon = 1e-12);
            }
            let still = encode((&unit * scale).view(), 2.1 * scale).unwrap();
            assert_relative_eq!(still[[0, 1]], 0.8, epsilon = 1e-12);
            assert_eq!(still.row(2).to_vec(), vec![0.0, 0.0], "scale {scale}");
        }
    }

    #[test]
    fn bad_input_is_refused() {
        let one = array![[0.0, 0.0]];
        assert!(matches!(encode(one.view(), 0.0), Err(Error::Shape { .. })));
        let nan = array![[0.0, 0.0], [1.0, 0.0], [f64::NAN, 0.0]];
        assert!(matches!(
            encode(nan.view(), 0.0),
            Err(Error::NonFinite { frame: 2, .. })
        ));
        let path = array![[0.0, 0.0], [1.0, 0.0]];
        assert!(matches!(
            encode(path.view(), -1.0),
            Err(Error::InvalidParameter {
                name: "min_step",
                ..
            })
        ));
    }
}
