//! The decoder's one configuration: every tunable of the model, validated once.
//!
//! `docs/decoder.md` says how each default was chosen and with which command.

use crate::error::{Error, Result};

/// Parameters of the decoder; build with [`DecoderConfig::new`] or take
/// [`DecoderConfig::default`].
///
/// Costs are in units of one frame's squared gradient distance (a unit gradient against
/// its exact description gradient costs `-2 kappa`, against a random one `0` on average).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecoderConfig {
    kappa: f64,
    segment_cost: f64,
    warp_cost: f64,
    max_stays: usize,
    max_skip: usize,
    sample_step: f64,
    tempo_range: (f64, f64),
    lap: f64,
    smoothing_frames: f64,
    floor_sigmas: f64,
    rest_radius: f64,
}

impl Default for DecoderConfig {
    fn default() -> Self {
        Self {
            kappa: 0.3,
            segment_cost: 3.0,
            warp_cost: 0.3,
            max_stays: 1,
            max_skip: 1,
            sample_step: 0.02,
            tempo_range: (0.35, 5.6),
            lap: 0.75,
            smoothing_frames: 1.5,
            floor_sigmas: 3.0,
            rest_radius: 0.07,
        }
    }
}

fn check(name: &'static str, value: f64, ok: bool, expected: &'static str) -> Result<()> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            expected,
            got: value,
        })
    }
}

impl DecoderConfig {
    /// Validates every field.
    ///
    /// - `kappa` in (0, 1]: a frame matches a state when its squared distance is below
    ///   `kappa` times the chance level `1 + ||p||^2`;
    /// - `segment_cost >= 0`: the cost of entering a description;
    /// - `warp_cost >= 0`: the cost of each frame that stays on a state and of each state
    ///   skipped;
    /// - `max_stays` in 0 ..= 16: the most frames one state may be held beyond the first
    ///   (local speed down to `1 / (1 + max_stays)` states per frame);
    /// - `max_skip` in 0 ..= 8: the most states one frame may skip (local speed up to
    ///   `1 + max_skip` states per frame);
    /// - `sample_step` in [0.001, 0.5]: the path length between two samples the decoder
    ///   reads, as a fraction of the stream's extent (its largest 2nd-to-98th percentile
    ///   coordinate range; never below the noise floor);
    /// - `tempo_range = (slowest, fastest)`, `1/16 <= slowest <= fastest <= 16`: the
    ///   description steps a performance may cover per sampling step; every description
    ///   is modelled at the tempos `slowest * sqrt(2)^k` up to `fastest` (`tempos`),
    ///   resampled to `max(2, round(l / tempo))` positions each;
    /// - `lap` in [0.5, 1): the fraction of a turn a cyclic description runs before it can
    ///   end (it is entered at `round(1 / (1 - lap))` phases);
    /// - `smoothing_frames` in [0, 20]: the Gaussian width (frames) the stream and the
    ///   descriptions are smoothed with;
    /// - `floor_sigmas >= 0`: steps shorter than this many standard deviations of a step of
    ///   the smoothed white tracker noise are "no motion";
    /// - `rest_radius` in [0, 0.5]: how far a resting hand wanders from where it stood
    ///   still, as a fraction of the stream's extent (as `sample_step`): the idle state is
    ///   anchored at its last still sample (its first before any), and a sample within this
    ///   distance of the anchor costs it as a still one once the idle run has drawn at
    ///   least this much path since the anchor (as unexplained before); `0`: only still
    ///   samples do. `docs/decoder.md` measures the default, 0.07.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first field out of range.
    #[allow(clippy::too_many_arguments)] // one argument per documented field, validated here
    pub fn new(
        kappa: f64,
        segment_cost: f64,
        warp_cost: f64,
        max_stays: usize,
        max_skip: usize,
        sample_step: f64,
        tempo_range: (f64, f64),
        lap: f64,
        smoothing_frames: f64,
        floor_sigmas: f64,
        rest_radius: f64,
    ) -> Result<Self> {
        check(
            "kappa",
            kappa,
            kappa > 0.0 && kappa <= 1.0,
            "a number in (0, 1]",
        )?;
        check(
            "segment_cost",
            segment_cost,
            segment_cost >= 0.0,
            "a finite number >= 0",
        )?;
        check(
            "warp_cost",
            warp_cost,
            warp_cost >= 0.0,
            "a finite number >= 0",
        )?;
        check(
            "max_stays",
            max_stays as f64,
            max_stays <= 16,
            "an integer in 0 ..= 16",
        )?;
        check(
            "max_skip",
            max_skip as f64,
            max_skip <= 8,
            "an integer in 0 ..= 8",
        )?;
        check(
            "sample_step",
            sample_step,
            (0.001..=0.5).contains(&sample_step),
            "a number in [0.001, 0.5]",
        )?;
        let (slowest, fastest) = tempo_range;
        check(
            "tempo_range",
            slowest,
            (1.0 / 16.0..=16.0).contains(&slowest),
            "(slowest, fastest) with 1/16 <= slowest <= fastest <= 16",
        )?;
        check(
            "tempo_range",
            fastest,
            (slowest..=16.0).contains(&fastest),
            "(slowest, fastest) with 1/16 <= slowest <= fastest <= 16",
        )?;
        check(
            "lap",
            lap,
            (0.5..1.0).contains(&lap),
            "a number in [0.5, 1)",
        )?;
        check(
            "smoothing_frames",
            smoothing_frames,
            (0.0..=20.0).contains(&smoothing_frames),
            "a number in [0, 20]",
        )?;
        check(
            "floor_sigmas",
            floor_sigmas,
            floor_sigmas >= 0.0,
            "a finite number >= 0",
        )?;
        check(
            "rest_radius",
            rest_radius,
            (0.0..=0.5).contains(&rest_radius),
            "a number in [0, 0.5]",
        )?;
        Ok(Self {
            kappa,
            segment_cost,
            warp_cost,
            max_stays,
            max_skip,
            sample_step,
            tempo_range,
            lap,
            smoothing_frames,
            floor_sigmas,
            rest_radius,
        })
    }

    /// The chance fraction `kappa`.
    #[must_use]
    pub fn kappa(&self) -> f64 {
        self.kappa
    }
    /// The cost of entering a description.
    #[must_use]
    pub fn segment_cost(&self) -> f64 {
        self.segment_cost
    }
    /// The cost of a stay or of one skipped state.
    #[must_use]
    pub fn warp_cost(&self) -> f64 {
        self.warp_cost
    }
    /// The most frames a state may be held beyond the first.
    #[must_use]
    pub fn max_stays(&self) -> usize {
        self.max_stays
    }
    /// The most states one frame may skip.
    #[must_use]
    pub fn max_skip(&self) -> usize {
        self.max_skip
    }
    /// The sampling step, a fraction of the stream's extent.
    #[must_use]
    pub fn sample_step(&self) -> f64 {
        self.sample_step
    }
    /// The slowest and fastest tempo modelled.
    #[must_use]
    pub fn tempo_range(&self) -> (f64, f64) {
        self.tempo_range
    }
    /// The tempos modelled: `slowest * sqrt(2)^k` for `k = 0, 1, ..` up to `fastest` (at
    /// most 17 of them): neighbouring copies lie a factor `sqrt(2)` apart, within the
    /// local warp of `1 / (1 + max_stays) .. 1 + max_skip` of each other at the defaults.
    #[must_use]
    pub fn tempos(&self) -> Vec<f64> {
        let (slowest, fastest) = self.tempo_range;
        let mut out = vec![slowest];
        while let Some(&last) = out.last() {
            let next = last * std::f64::consts::SQRT_2;
            if next > fastest * (1.0 + 1e-9) {
                break;
            }
            out.push(next);
        }
        out
    }
    /// The fraction of a turn a cyclic description runs before it can end.
    #[must_use]
    pub fn lap(&self) -> f64 {
        self.lap
    }
    /// The smoothing width, frames.
    #[must_use]
    pub fn smoothing_frames(&self) -> f64 {
        self.smoothing_frames
    }
    /// The noise floor, in standard deviations of a smoothed noise step.
    #[must_use]
    pub fn floor_sigmas(&self) -> f64 {
        self.floor_sigmas
    }
    /// The rest radius, a fraction of the stream's extent.
    #[must_use]
    pub fn rest_radius(&self) -> f64 {
        self.rest_radius
    }
    /// The entry phases of a cyclic description: `round(1 / (1 - lap))`.
    #[must_use]
    pub fn phases(&self) -> usize {
        // lap < 1 is validated, so the quotient is finite and >= 2
        let phases = (1.0 / (1.0 - self.lap)).round();
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // in 2 ..= 2^53
        let phases = phases as usize;
        phases.max(2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_new_names_the_bad_field() {
        let d = DecoderConfig::default();
        let again = DecoderConfig::new(
            d.kappa,
            d.segment_cost,
            d.warp_cost,
            d.max_stays,
            d.max_skip,
            d.sample_step,
            d.tempo_range,
            d.lap,
            d.smoothing_frames,
            d.floor_sigmas,
            d.rest_radius,
        )
        .unwrap();
        assert_eq!(again, d);
        assert_eq!(d.phases(), 4);
        let tempos = d.tempos();
        assert_eq!(tempos.len(), 9);
        assert!((tempos[8] - 5.6).abs() < 1e-9, "{tempos:?}");
        let bad = DecoderConfig::new(0.3, 1.0, 0.1, 3, 1, 0.02, (2.0, 1.0), 0.75, 1.5, 3.0, 0.1)
            .unwrap_err();
        assert!(bad.to_string().starts_with("tempo_range:"));
        let bad = DecoderConfig::new(0.0, 1.0, 0.1, 3, 1, 0.02, (0.7, 5.6), 0.75, 1.5, 3.0, 0.1)
            .unwrap_err();
        assert!(bad.to_string().starts_with("kappa:"));
        let bad = DecoderConfig::new(0.3, 1.0, 0.1, 3, 1, 0.02, (0.7, 5.6), 1.0, 1.5, 3.0, 0.1)
            .unwrap_err();
        assert!(bad.to_string().starts_with("lap:"));
        let bad = DecoderConfig::new(
            0.3,
            f64::NAN,
            0.1,
            3,
            1,
            0.02,
            (0.7, 5.6),
            0.75,
            1.5,
            3.0,
            0.1,
        )
        .unwrap_err();
        assert!(bad.to_string().starts_with("segment_cost:"));
        let bad = DecoderConfig::new(0.3, 1.0, 0.1, 3, 1, 0.02, (0.7, 5.6), 0.75, 1.5, 3.0, 0.6)
            .unwrap_err();
        assert!(bad.to_string().starts_with("rest_radius:"));
    }
}
