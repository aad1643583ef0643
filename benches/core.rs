//! Criterion benches of the core, one group per module; throughput in frames (gradients),
//! so results read as frames/s. Inputs are seeded and built outside the timed closures.
//!
//! The realistic case is a 60 s motion at 30 fps against 24 descriptions; the large case
//! is 10^6 frames (issue #2's speed goal: N = 24 descriptions of lengths 15..60, d = 2).

// A bench may unwrap its own well-formed inputs and cast small seeded sizes.
#![allow(
    clippy::unwrap_used,
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss
)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use ndarray::Array2;

use primimit::decoder::{self, DecoderConfig, Model};
use primimit::encoding::GradientStream;
use primimit::response::{self, InstructionSet, Kernel, PrimitiveBank, ResponseConfig};
use primimit::segment;

/// A small deterministic generator (`SplitMix64`), so the bench needs no RNG crate.
struct SplitMix(u64);
impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A smooth random hand path of `frames` positions (pixels) and 24 descriptions of lengths
/// 15..60 cut from another such path.
fn inputs(frames: usize, seed: u64) -> (Array2<f64>, PrimitiveBank) {
    let (trajectory, descriptions) = path_and_descriptions(frames, seed);
    let views: Vec<_> = descriptions.iter().map(|d| d.view()).collect();
    (trajectory, PrimitiveBank::new(&views).unwrap())
}

/// What [`inputs`] builds its bank from: the path and the descriptions' unit gradients.
fn path_and_descriptions(frames: usize, seed: u64) -> (Array2<f64>, Vec<Array2<f64>>) {
    let mut rng = SplitMix(seed);
    let path = |rng: &mut SplitMix, n: usize| {
        let mut out = Array2::zeros((n, 2));
        let (mut heading, mut x, mut y) = (0.0_f64, 0.0, 0.0);
        for t in 0..n {
            heading += (rng.next() - 0.5) * 0.6;
            x += heading.cos() * 2.0 + (rng.next() - 0.5);
            y += heading.sin() * 2.0 + (rng.next() - 0.5);
            out[[t, 0]] = x;
            out[[t, 1]] = y;
        }
        out
    };
    let trajectory = path(&mut rng, frames);
    let source = path(&mut rng, 3000);
    let descriptions: Vec<Array2<f64>> = (0..24)
        .map(|i| {
            let len = 15 + (rng.next() * 46.0) as usize;
            let start = i * 100;
            let cut =
                source.slice_axis(ndarray::Axis(0), ndarray::Slice::from(start..=start + len));
            primimit::encoding::encode(cut, 0.0).unwrap()
        })
        .collect();
    (trajectory, descriptions)
}

/// The CPU model and its SIMD flags (Linux's /proc/cpuinfo), for the bench's log.
fn cpu() -> String {
    let text = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |name: &str| {
        text.lines()
            .find(|l| l.split(':').next().is_some_and(|k| k.trim() == name))
            .and_then(|l| l.split_once(':'))
            .map_or(String::new(), |(_, v)| v.trim().to_string())
    };
    let flags = field("flags");
    let simd: Vec<&str> = flags
        .split_whitespace()
        .filter(|f| ["avx", "avx2", "fma", "avx512f", "avx512vl"].contains(f))
        .collect();
    format!("{} (SIMD flags: {})", field("model name"), simd.join(" "))
}

fn bench_response(c: &mut Criterion) {
    let runs: Vec<&str> = InstructionSet::FORCED
        .into_iter()
        .filter(|s| s.is_available())
        .map(InstructionSet::name)
        .collect();
    eprintln!("{}; instruction sets run: {}", cpu(), runs.join(", "));
    let mut group = c.benchmark_group("response");
    group.sample_size(10);
    for frames in [1_800_usize, 10_000, 1_000_000] {
        let (trajectory, bank) = inputs(frames + 1, 7);
        let stream = GradientStream::encode(trajectory.view(), 0.0).unwrap();
        group.throughput(Throughput::Elements(frames as u64));
        for (name, kernel, threads) in [
            ("fast_ql_2threads", Kernel::Fast, 2),
            ("fast_ql_1thread", Kernel::Fast, 1),
            ("direct_ql_2threads", Kernel::Direct, 2),
        ] {
            if kernel == Kernel::Direct && frames > 10_000 {
                continue; // minutes per sample; the Python table times it on 10^6 once
            }
            let config = ResponseConfig::new(kernel, threads).unwrap();
            group.bench_with_input(BenchmarkId::new(name, frames), &stream, |b, s| {
                b.iter(|| response::best_response(s, &bank, &config).unwrap());
            });
        }
        let config = ResponseConfig::new(Kernel::Fast, 2).unwrap();
        // each instruction set this CPU runs, forced (scalar on the small cases only)
        for set in InstructionSet::FORCED {
            let Some(forced) = config.with_instruction_set(set) else {
                continue;
            };
            if set == InstructionSet::Scalar && frames > 10_000 {
                continue;
            }
            let name = format!("fast_{}_ql_2threads", set.name());
            group.bench_with_input(BenchmarkId::new(name, frames), &stream, |b, s| {
                b.iter(|| response::best_response(s, &bank, &forced).unwrap());
            });
        }
        group.bench_with_input(
            BenchmarkId::new("fast_full_2threads", frames),
            &stream,
            |b, s| {
                b.iter(|| response::responses(s, &bank, &config).unwrap());
            },
        );
    }
    group.finish();
}

/// The decoder (`decoder::decode`, `mode="decoder"`) at its default configuration on a
/// 20,000-frame path against the 24 descriptions; throughput in frames. (It reads about
/// two orders of magnitude fewer frames per second than the response kernel: about 22,000
/// states per sample; `benches/README.md`.) Cases `decoder/<set>/<threads>threads`: the
/// Viterbi step on each instruction set this CPU runs (`best`: the widest), one thread,
/// and the widest on two.
fn bench_decoder(c: &mut Criterion) {
    let (trajectory, descriptions) = path_and_descriptions(20_001, 13);
    let views: Vec<_> = descriptions.iter().map(|d| d.view()).collect();
    let competing: Vec<usize> = (0..views.len()).collect();
    let model = Model::new(&views, &competing, &DecoderConfig::default()).unwrap();
    let mut group = c.benchmark_group("decoder");
    group
        .sample_size(10)
        .throughput(Throughput::Elements(20_000));
    let sets = InstructionSet::FORCED
        .into_iter()
        .map(|set| (set, 1))
        .chain([(InstructionSet::Best, 2)]);
    for (set, threads) in sets {
        let Some(model) = model.clone().with_instruction_set(set) else {
            continue; // not on this CPU
        };
        let id = format!("{}/{threads}threads", set.name());
        group.bench_function(BenchmarkId::new(id, 20_000), |b| {
            b.iter(|| decoder::decode(trajectory.view(), &model, threads, None).unwrap());
        });
    }
    group.finish();
}

fn bench_encoding_and_segments(c: &mut Criterion) {
    let (trajectory, bank) = inputs(1_000_001, 11);
    let stream = GradientStream::encode(trajectory.view(), 0.0).unwrap();
    let best = response::best_response(&stream, &bank, &ResponseConfig::default()).unwrap();
    let mut group = c.benchmark_group("encoding");
    group
        .sample_size(10)
        .throughput(Throughput::Elements(1_000_000));
    group.bench_function("encode/1000000", |b| {
        b.iter(|| GradientStream::encode(trajectory.view(), 0.0).unwrap());
    });
    group.finish();
    let mut group = c.benchmark_group("segment");
    group
        .sample_size(10)
        .throughput(Throughput::Elements(1_000_000));
    group.bench_function("segment/1000000", |b| {
        b.iter(|| segment::segment(&best.best, &best.response, 0.2).unwrap());
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_response,
    bench_decoder,
    bench_encoding_and_segments
);
criterion_main!(benches);
