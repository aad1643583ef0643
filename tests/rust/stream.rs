//! The live stream against the batch decoder: with the batch's levels and a lag longer
//! than the stream, the same segments bit for bit, whatever the chunking; with a short
//! lag, every decision within it.

use ndarray::{Array2, ArrayView2, Axis, Slice};
use primimit::decoder::{
    decode, decode_given, DecodedSegment, DecoderConfig, Levels, Model, Stream, StreamConfig,
    StreamOutput,
};
use primimit::interrupt::Stop;
use proptest::prelude::*;

/// Rows `a .. b` (the `s!` macro's `allow(unsafe_code)` clashes with the crate's forbid).
fn rows(x: ArrayView2<'_, f64>, a: usize, b: usize) -> ArrayView2<'_, f64> {
    x.slice_axis_move(Axis(0), Slice::from(a..b))
}

/// A small deterministic generator (tests only).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn line(dx: f64, dy: f64, n: usize) -> Array2<f64> {
    let norm = dx.hypot(dy);
    Array2::from_shape_fn((n, 2), |(_, c)| if c == 0 { dx / norm } else { dy / norm })
}

fn circle(n: usize) -> Array2<f64> {
    Array2::from_shape_fn((n, 2), |(j, c)| {
        let a = std::f64::consts::TAU * (j as f64 + 0.5) / n as f64;
        if c == 0 {
            -a.sin()
        } else {
            a.cos()
        }
    })
}

fn model() -> Model {
    // a rest radius, so that the stream is held to the batch with the idle anchor at work
    let config =
        DecoderConfig::new(0.3, 3.0, 0.3, 1, 1, 0.02, (0.5, 2.0), 0.75, 1.5, 3.0, 0.1).unwrap();
    let descriptions = [
        line(1.0, 0.0, 20),
        line(0.0, -1.0, 20),
        line(-1.0, 1.0, 20),
        circle(40),
    ];
    let views: Vec<_> = descriptions.iter().map(|d| d.view()).collect();
    Model::new(&views, &[0, 0, 0, 1], &config).unwrap()
}

/// Strokes, circles and pauses with tracker jitter; `gaps` NaN rows now and then.
fn performance(seed: u64, n: usize, gaps: bool) -> Array2<f64> {
    let mut rng = Lcg(seed);
    let mut out = Array2::zeros((n, 2));
    let (mut x, mut y) = (100.0, 100.0);
    let mut t = 0;
    while t < n {
        let kind = rng.next();
        let len = 8 + (rng.next() * 40.0) as usize;
        let speed = 1.0 + 4.0 * rng.next();
        let angle = std::f64::consts::TAU * rng.next();
        for k in 0..len.min(n - t) {
            if kind < 0.5 {
                x += speed * angle.cos();
                y += speed * angle.sin();
            } else if kind < 0.8 {
                let a = angle + std::f64::consts::TAU * k as f64 / len as f64;
                x += speed * a.cos();
                y += speed * a.sin();
            }
            out[[t + k, 0]] = x + 0.3 * (rng.next() - 0.5);
            out[[t + k, 1]] = y + 0.3 * (rng.next() - 0.5);
        }
        t += len;
        // pull back towards the middle so the stream stays in a workspace
        x = 0.8 * x + 20.0;
        y = 0.8 * y + 20.0;
    }
    if gaps {
        let mut t = 30 + (rng.next() * 60.0) as usize;
        while t + 3 < n {
            let width = 1 + (rng.next() * 3.0) as usize;
            out.slice_axis_mut(Axis(0), Slice::from(t..t + width))
                .fill(f64::NAN);
            t += 40 + (rng.next() * 80.0) as usize;
        }
    }
    out
}

/// The stream's output over `trajectory` pushed in chunks of the sizes given (cycled).
fn streamed(
    stream: &mut Stream,
    trajectory: ArrayView2<'_, f64>,
    chunks: &[usize],
) -> StreamOutput {
    let mut all = StreamOutput::default();
    let mut add = |out: StreamOutput| {
        all.segments.extend(out.segments);
        all.decided.extend(out.decided);
        all.idle.extend(out.idle);
        all.runs.extend(out.runs);
    };
    let mut t = 0;
    let mut k = 0;
    while t < trajectory.nrows() {
        let size = chunks[k % chunks.len()].max(1).min(trajectory.nrows() - t);
        add(stream.push(rows(trajectory, t, t + size)).unwrap());
        t += size;
        k += 1;
    }
    add(stream.flush().unwrap());
    all
}

fn long_lag() -> StreamConfig {
    StreamConfig::new(86_400.0, 0.0, f64::INFINITY).unwrap()
}

fn idle_frames(idle: &[bool]) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start = None;
    for (t, &flag) in idle.iter().enumerate() {
        match (flag, start) {
            (true, None) => start = Some(t),
            (false, Some(a)) => {
                runs.push((a, t - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(a) = start {
        runs.push((a, idle.len() - 1));
    }
    runs
}

/// Merges idle spans that touch (the stream reports the pieces one by one).
fn merged(spans: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for &(a, b) in spans {
        match out.last_mut() {
            Some(last) if last.1 + 1 == a => last.1 = b,
            _ => out.push((a, b)),
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn a_long_lag_gives_the_batch_segments_for_any_chunking(
        seed in 0u64..1_000_000,
        n in 60usize..400,
        chunks in prop::collection::vec(1usize..120, 1..6),
    ) {
        let model = model();
        let trajectory = performance(seed, n, false);
        let batch = decode(trajectory.view(), &model, 1, None).unwrap();
        let run = &batch.runs[0];
        let levels = Levels { floor: Some(run.floor), extent: Some(run.extent) };
        let mut stream = Stream::new(model.clone(), long_lag(), 30.0, levels).unwrap();
        let out = streamed(&mut stream, trajectory.view(), &chunks);
        prop_assert_eq!(&out.segments, &batch.segments);
        prop_assert_eq!(merged(&out.idle), idle_frames(&batch.idle));
        let mut one = Stream::new(model, long_lag(), 30.0, levels).unwrap();
        let by_one = streamed(&mut one, trajectory.view(), &[1]);
        prop_assert_eq!(&by_one.segments, &out.segments);
        prop_assert_eq!(&by_one.decided, &out.decided);
    }

    #[test]
    fn gaps_split_runs_as_the_batch_does(
        seed in 0u64..1_000_000,
        chunks in prop::collection::vec(1usize..80, 1..4),
    ) {
        let model = model();
        let trajectory = performance(seed, 360, true);
        let levels = Levels { floor: Some(0.05), extent: Some(150.0) };
        let batch = decode_given(trajectory.view(), &model, 1, levels, &Stop::new()).unwrap();
        let mut stream = Stream::new(model, long_lag(), 30.0, levels).unwrap();
        let out = streamed(&mut stream, trajectory.view(), &chunks);
        prop_assert_eq!(&out.segments, &batch.segments);
        prop_assert_eq!(out.runs.len(), batch.runs.len());
    }

    #[test]
    fn a_short_lag_decides_within_it_and_chunks_change_nothing(
        seed in 0u64..1_000_000,
        chunks in prop::collection::vec(1usize..200, 1..4),
    ) {
        let model = model();
        let trajectory = performance(seed, 500, false);
        let levels = Levels { floor: Some(0.05), extent: Some(150.0) };
        let config = StreamConfig::new(0.5, 0.0, 6.0).unwrap();
        let mut stream = Stream::new(model.clone(), config, 30.0, levels).unwrap();
        let out = streamed(&mut stream, trajectory.view(), &[1]);
        let last = trajectory.nrows() - 1;
        for (segment, &decided) in out.segments.iter().zip(&out.decided) {
            // 15 frames of lag; the flush decides the last ones
            prop_assert!(decided <= segment.last + 1 + 15 || decided == last,
                "{} decided at {decided}", segment.last);
        }
        let mut chunked = Stream::new(model, config, 30.0, levels).unwrap();
        let again = streamed(&mut chunked, trajectory.view(), &chunks);
        prop_assert_eq!(&again.segments, &out.segments);
    }
}

#[test]
fn warm_up_measures_the_levels_and_decides_after_it() {
    let model = model();
    let trajectory = performance(7, 300, false);
    let config = StreamConfig::new(1.0, 2.0, 6.0).unwrap();
    let mut stream = Stream::new(model, config, 30.0, Levels::default()).unwrap();
    let first = stream.push(rows(trajectory.view(), 0, 59)).unwrap();
    assert!(first.segments.is_empty() && stream.levels().is_none());
    let out = streamed(&mut stream, rows(trajectory.view(), 59, 300), &[7]);
    let (floor, extent) = stream.levels().unwrap();
    assert!(floor > 0.0 && extent > 10.0, "{floor} {extent}");
    assert!(out.decided.iter().all(|&d| d >= 59));
    let segments: Vec<&DecodedSegment> = out.segments.iter().collect();
    assert!(!segments.is_empty());
}

#[test]
fn bad_input_is_refused_whole() {
    let mut stream = Stream::new(model(), long_lag(), 30.0, Levels::default()).unwrap();
    let mut frames = Array2::zeros((4, 2));
    frames[[2, 1]] = f64::INFINITY;
    let error = stream.push(frames.view()).unwrap_err();
    assert!(error.to_string().contains("frame 2"), "{error}");
    assert_eq!(stream.received(), 0);
    assert!(stream.push(Array2::zeros((3, 3)).view()).is_err());
    assert!(Stream::new(model(), long_lag(), 0.0, Levels::default()).is_err());
    let bad = Levels {
        floor: Some(-1.0),
        extent: None,
    };
    assert!(Stream::new(model(), long_lag(), 30.0, bad).is_err());
}
