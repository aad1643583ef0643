//! Whole-segment matching (the last paragraph of the paper's Sec. 5.3): pre-cut movements
//! against every description of a set, by dynamic time warping of unit gradients.
//!
//! Each segment (a `(T, d)` trajectory) and each description (its `(l_i, d)` gradients,
//! unravelled to a path from the origin) is resampled to `length + 1` positions evenly
//! spaced in time and re-encoded to `length` unit gradients (Eq. 1); the distance of a pair
//! is the DTW cost of their gradients (squared Euclidean local cost), within a band of
//! `|i - j| <= band` gradients or unbanded. Costs are dimensionless: `0` for identical
//! directions, at most `4 (2 length - 1)`.
//!
//! Work is split into fixed tiles of segments x descriptions (each resampled once per tile),
//! run in parallel; a distance depends only on its pair, so results are identical for any
//! thread count. Memory is the `S x N` result plus, per running tile, the tile's resampled
//! gradients: never `S + N` resampled sequences at once.

mod descriptions;
mod dtw;
mod resample;

use ndarray::{Array2, ArrayView2};

use crate::encoding::check_trajectory;
use crate::error::{Error, Result};
use crate::response::ResponseConfig;
use crate::{memory, parallel};

pub use descriptions::Descriptions;

/// Segments per work tile.
const TILE_SEGMENTS: usize = 32;
/// Descriptions per work tile.
const TILE_DESCRIPTIONS: usize = 32;

/// How to match: the common length, the band and the threads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MatchConfig {
    length: usize,
    band: Option<usize>,
    threads: usize,
}

impl MatchConfig {
    /// Longest common length accepted, in gradients. Resampling a few seconds of movement
    /// to more positions than it has frames adds nothing; this bounds the per-sequence
    /// memory (`length x d` floats) and the unbanded work (`length^2` per pair).
    pub const MAX_LENGTH: usize = 4096;

    /// A configuration: `length` gradients (`1 ..= MAX_LENGTH`), `band` the largest index
    /// offset `|i - j|` of the warping path (`None`: no band; `Some(0)` is the squared Eq. 3
    /// distance), `threads` 0 for every core.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `length` (with the limit) or `threads`.
    pub fn new(length: usize, band: Option<usize>, threads: usize) -> Result<Self> {
        if !(1..=Self::MAX_LENGTH).contains(&length) {
            return Err(Error::InvalidParameter {
                name: "length",
                expected: "an integer from 1 to 4096",
                got: length as f64,
            });
        }
        // validates `threads` with the response's own bound and message
        ResponseConfig::new(crate::response::Kernel::Direct, threads)?;
        Ok(Self {
            length,
            band,
            threads,
        })
    }

    /// The common length in gradients.
    #[must_use]
    pub fn length(&self) -> usize {
        self.length
    }

    /// The band, `None` for none.
    #[must_use]
    pub fn band(&self) -> Option<usize> {
        self.band
    }

    /// Threads; 0 means every core.
    #[must_use]
    pub fn threads(&self) -> usize {
        self.threads
    }
}

/// DTW costs of one segment to every description: a vector of N.
///
/// # Errors
/// As [`distance_matrix`], naming `segment_trajectory`.
///
/// # Examples
/// ```
/// use ndarray::array;
/// use primimit::matching::{distances, Descriptions, MatchConfig};
/// let right = array![[1.0, 0.0], [1.0, 0.0]];
/// let up = array![[0.0, -1.0], [0.0, -1.0], [0.0, -1.0]];
/// let set = Descriptions::from_views(&[right.view(), up.view()]).unwrap();
/// let stroke = array![[0.0, 0.0], [5.0, 0.0], [9.0, 0.0]];
/// let config = MatchConfig::new(8, Some(1), 1).unwrap();
/// let d = distances(stroke.view(), &set, &config).unwrap();
/// assert_eq!(d[0], 0.0);
/// assert_eq!(d[1], 16.0); // eight gradients, each sqrt(2) away
/// ```
pub fn distances(
    segment_trajectory: ArrayView2<'_, f64>,
    descriptions: &Descriptions,
    config: &MatchConfig,
) -> Result<Vec<f64>> {
    check_segment("segment_trajectory", segment_trajectory, descriptions)?;
    Ok(matrix(&[segment_trajectory], descriptions, config)?
        .into_raw_vec_and_offset()
        .0)
}

/// DTW costs of every segment to every description: an `(S, N)` array (`S` may be 0).
///
/// # Errors
/// [`Error::Shape`] naming `segments` for a segment whose `d` is not the descriptions' or that has
/// fewer than two frames, [`Error::NonFinite`] for NaN or infinity in one.
pub fn distance_matrix(
    segments: &[ArrayView2<'_, f64>],
    descriptions: &Descriptions,
    config: &MatchConfig,
) -> Result<Array2<f64>> {
    for segment in segments {
        check_segment("segments", *segment, descriptions)?;
    }
    if segments.len().checked_mul(descriptions.len()).is_none() {
        return Err(Error::shape(
            "segments",
            "fewer segments x descriptions than addressable",
            &[segments.len(), descriptions.len()],
        ));
    }
    matrix(segments, descriptions, config)
}

fn check_segment(
    name: &'static str,
    segment: ArrayView2<'_, f64>,
    descriptions: &Descriptions,
) -> Result<()> {
    check_trajectory(name, segment)?;
    if segment.ncols() == descriptions.n_dims() {
        Ok(())
    } else {
        Err(Error::shape(
            name,
            format!(
                "n_dims {} to match the primitive set",
                descriptions.n_dims()
            ),
            &[segment.nrows(), segment.ncols()],
        ))
    }
}

/// The checked computation: tiles of segments x descriptions, in parallel.
fn matrix(
    segments: &[ArrayView2<'_, f64>],
    descriptions: &Descriptions,
    config: &MatchConfig,
) -> Result<Array2<f64>> {
    let (n_segments, n_descriptions) = (segments.len(), descriptions.len());
    // the S x N result first, fallibly: no tile is worked on for a result that cannot fit
    let mut result = memory::zeros(
        "match distances (segments x descriptions)",
        (n_segments, n_descriptions),
    )?;
    let tiles: Vec<(usize, usize)> = (0..n_segments)
        .step_by(TILE_SEGMENTS)
        .flat_map(|s| {
            (0..n_descriptions)
                .step_by(TILE_DESCRIPTIONS)
                .map(move |p| (s, p))
        })
        .collect();
    let length = config.length;
    let work = |(s0, p0): (usize, usize)| -> Result<Vec<f64>> {
        let s1 = (s0 + TILE_SEGMENTS).min(n_segments);
        let p1 = (p0 + TILE_DESCRIPTIONS).min(n_descriptions);
        let mut resampler =
            resample::Resampler::new(descriptions.n_dims(), length, s1 - s0 + p1 - p0);
        for segment in &segments[s0..s1] {
            resampler.push_trajectory(*segment);
        }
        for i in p0..p1 {
            resampler.push_description(descriptions, i);
        }
        let mut rows = resampler.finish()?;
        let columns = rows.split_off(s1 - s0);
        let lanes: Vec<dtw::Interleaved> = columns
            .chunks(dtw::LANES)
            .map(|group| dtw::interleave(&group.iter().map(Vec::as_slice).collect::<Vec<_>>()))
            .collect();
        let costs = dtw::tile(&rows, &lanes, descriptions.n_dims(), config.band);
        let mut out = memory::with_capacity(
            "match distances (segments x descriptions)",
            &[rows.len(), columns.len()],
        )?;
        for row in costs.chunks_exact(lanes.len()) {
            for (group, lane) in columns.chunks(dtw::LANES).zip(row) {
                out.extend_from_slice(&lane[..group.len()]);
            }
        }
        Ok(out)
    };
    let done = parallel::map(config.threads, tiles.clone(), work);
    let done = done.into_iter().collect::<Result<Vec<_>>>()?;
    for ((s0, p0), values) in tiles.into_iter().zip(done) {
        let width = (p0 + TILE_DESCRIPTIONS).min(n_descriptions) - p0;
        for (r, row) in values.chunks_exact(width).enumerate() {
            for (c, &v) in row.iter().enumerate() {
                result[[s0 + r, p0 + c]] = v;
            }
        }
    }
    Ok(result)
}
