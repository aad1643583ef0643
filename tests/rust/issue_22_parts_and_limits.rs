//! Issue 22, items 5 and 8. A Rust allocation failure aborted Python (calibrated
//! `classify` with 20,000 descriptions under a 1.2 GiB address-space limit died by SIGABRT
//! in `decode_with_boundaries`), and Ctrl-C waited for the whole paper-mode kernel (17 s on
//! 3e7 frames). Now buffers sized by the input are allocated fallibly
//! ([`Error::Allocation`]), the response runs in parts the binding checks signals between,
//! and the dynamic programmes check a [`Stop`]. The parts must give the whole call's
//! results bit for bit, with part boundaries inside windows. (The size checks themselves
//! are unit tests of `rust/memory.rs`; an allocation refused under an address-space limit
//! is `tests/test_hostile_rust.py`'s.)

use ndarray::{Array2, Axis, Slice};
use proptest::prelude::*;

use primimit::decoder::{self, DecoderConfig, Model};
use primimit::encoding::GradientStream;
use primimit::error::Error;
use primimit::interrupt::Stop;
use primimit::response::{self, Kernel, PrimitiveBank, ResponseConfig};

/// A smooth random path of `n` frames (random steps, seeded by proptest's values).
fn path(n: usize, d: usize, seed: u64) -> Array2<f64> {
    let mut state = seed | 1;
    let mut next = move || {
        // xorshift64*: a fixed, dependency-free generator
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1_u64 << 53) as f64 - 0.5
    };
    let mut out = Array2::zeros((n, d));
    for t in 1..n {
        for k in 0..d {
            out[[t, k]] = out[[t - 1, k]] + next() + if k == 0 { 0.2 } else { 0.0 };
        }
    }
    out
}

/// Descriptions cut from the trajectory's own gradients at `cuts` (start, length).
fn bank(trajectory: &Array2<f64>, cuts: &[(usize, usize)]) -> PrimitiveBank {
    let gradients = primimit::encoding::encode(trajectory.view(), 0.0).unwrap();
    let cut: Vec<Array2<f64>> = cuts
        .iter()
        .map(|&(s, l)| {
            gradients
                .slice_axis(Axis(0), Slice::from(s..s + l))
                .to_owned()
        })
        .collect();
    let views: Vec<_> = cut.iter().map(|c| c.view()).collect();
    PrimitiveBank::new(&views).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// Parts of whole blocks, of any length, concatenate to the whole-stream call exactly
    /// (Q, L and R), for both kernels; descriptions up to 1500 gradients long, so windows
    /// straddle part boundaries.
    #[test]
    fn parts_are_the_whole_call_bit_for_bit(
        seed in any::<u64>(),
        n in 1500_usize..6000,
        d in 2_usize..=3,
        blocks in 1_usize..4,
        cuts in prop::collection::vec((0_usize..1000, 1_usize..1500), 1..5),
        direct in any::<bool>(),
    ) {
        let trajectory = path(n, d, seed);
        let stream = GradientStream::encode(trajectory.view(), 0.0).unwrap();
        let cuts: Vec<_> = cuts.iter().map(|&(s, l)| (s, l.min(stream.len() - s))).collect();
        let bank = bank(&trajectory, &cuts);
        let kernel = if direct { Kernel::Direct } else { Kernel::Fast };
        let config = ResponseConfig::new(kernel, 2).unwrap();
        let whole = response::responses(&stream, &bank, &config).unwrap();
        let part = blocks * 1024;
        let m = stream.len();
        let mut matrix = Array2::zeros((bank.len(), m));
        let (mut best, mut best_r) = (vec![0_i64; m], vec![0.0; m]);
        let (mut q, mut l) = (vec![0_i64; m], vec![0.0; m]);
        for start in (0..m).step_by(part) {
            let end = (start + part).min(m);
            let columns = matrix.slice_axis_mut(Axis(1), Slice::from(start..end));
            response::responses_part(
                &stream, &bank, &config, start, columns,
                &mut best[start..end], &mut best_r[start..end],
            ).unwrap();
            response::best_response_part(
                &stream, &bank, &config, start, &mut q[start..end], &mut l[start..end],
            ).unwrap();
        }
        // bit for bit: compare the bits, so that equal NaNs would not hide a difference
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        prop_assert_eq!(&best, &whole.best.best);
        prop_assert_eq!(&q, &whole.best.best);
        prop_assert_eq!(bits(&best_r), bits(&whole.best.response));
        prop_assert_eq!(bits(&l), bits(&whole.best.response));
        prop_assert_eq!(
            bits(matrix.as_slice().unwrap()),
            bits(whole.responses.as_slice().unwrap())
        );
    }
}

#[test]
fn a_part_must_start_on_a_block_and_stay_in_the_stream() {
    let trajectory = path(3000, 2, 7);
    let stream = GradientStream::encode(trajectory.view(), 0.0).unwrap();
    let bank = bank(&trajectory, &[(10, 30)]);
    let config = ResponseConfig::default();
    let (mut q, mut l) = (vec![0_i64; 100], vec![0.0; 100]);
    let e = response::best_response_part(&stream, &bank, &config, 100, &mut q, &mut l);
    assert!(matches!(
        e,
        Err(Error::InvalidParameter { name: "start", .. })
    ));
    let e = response::best_response_part(&stream, &bank, &config, 2048, &mut q[..], &mut l[..]);
    assert!(e.is_ok());
    let (mut q, mut l) = (vec![0_i64; 1000], vec![0.0; 1000]);
    let e = response::best_response_part(&stream, &bank, &config, 2048, &mut q, &mut l);
    assert!(matches!(e, Err(Error::Shape { name: "best", .. })));
    let e = response::best_response_part(&stream, &bank, &config, 0, &mut q, &mut l[..10]);
    assert!(matches!(
        e,
        Err(Error::Shape {
            name: "response",
            ..
        })
    ));
    // the part length is whole blocks, fewer for a costlier bank
    let long = response::part_length(&bank);
    let costly = response::part_length(&self::bank(&trajectory, &[(0, 2000); 40]));
    assert!(long % 1024 == 0 && costly % 1024 == 0 && costly >= 1024 && costly < long);
}

#[test]
fn a_requested_stop_ends_the_decoder() {
    let trajectory = path(20_000, 2, 11);
    let stop = Stop::new();
    stop.request();
    let gradients = primimit::encoding::encode(trajectory.view(), 0.0).unwrap();
    let pieces: Vec<_> = [(0, 20), (500, 35)]
        .iter()
        .map(|&(s, l)| gradients.slice_axis(Axis(0), Slice::from(s..s + l)))
        .collect();
    let views = pieces;
    let model = Model::new(&views, &[0, 1], &DecoderConfig::default()).unwrap();
    let e = decoder::decode_with_stop(trajectory.view(), &model, 1, None, &stop);
    assert_eq!(e.err(), Some(Error::Interrupted));
}
