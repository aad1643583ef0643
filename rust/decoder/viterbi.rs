//! One-pass dynamic programming over the model's states (Ney 1984's connected-template
//! recognition): the cheapest explanation of a stream of samples (gradients) as a
//! sequence of description segments, idle runs and unexplained samples.
//!
//! `D_s(t)` is the cheapest cost of samples `0 ..= t` with sample `t` on state `s`;
//! `F(t)` (the pool) the cheapest cost of samples `0 ..= t` ending between segments:
//!
//! ```text
//! F(-1) = 0
//! D_s(t) = cost(g_t, s) + min( D_s(t-1) + warp,                      stay
//!                              D_{s-1-m}(t-1) + m warp  (m <= max_skip, inside a chain),
//!                              F(t-1) + segment_cost    (s an entry state) )
//! I(t)   = i(g_t, x_t, a) - kappa + min(I(t-1), F(t-1))               idle
//! F(t)   = min( F(t-1) + 0 (unexplained), I(t), min_{s exit} D_s(t) )
//! ```
//!
//! The idle run is anchored at `a`: the position `x` of its last still sample (weight 0),
//! or of its first (the sample at which it took `F(t-1)`) before any; `l` is the path its
//! samples drew since (the distances between consecutive positions). `i(g, x, a)` is
//! `||g||^2` when `x` lies outside the rest radius `r` of `a`; inside, `0` (a still sample)
//! once `l >= r` (the hand has drawn more path than the radius and is still within it: it
//! winds about where it stood), and `min(||g||^2, kappa)` (a moving sample costs the idle
//! state what it costs unexplained) before.
//!
//! Each state carries the first sample of the segment it is in, so the traceback needs only
//! the pool's choice per sample (`O(T)` memory: which description, idle or nothing ended at
//! `t`, and where it began); the alignment inside a segment is recovered afterwards
//! ([`super::align`]). Ties go to the earlier candidate in the order written above (stay,
//! then advance, then skips, then entry; unexplained, then idle, then exits by state), so
//! the result is deterministic.

use pulp::Arch;

use super::active::{self, Buffers, Links, Positions};
use super::dense::{DenseOp, Tables};
use super::model::{Model, BLOCKED};
use crate::error::Result;
use crate::interrupt::Stop;
use crate::memory;

/// Frames between two checks of the caller's [`Stop`] (a few tens of milliseconds).
const STOP_FRAMES: usize = 1024;

/// A step visits only the reachable positions while fewer than `1 / SPARSE_BELOW` of the
/// positions can be finite, and every position otherwise. Both give the same bits, so this
/// sets the speed alone: with the vectorised full step, 16 to 64 and "never sparse" ran the
/// six test motions and a live stream about equally fast and 1.5x faster than 2
/// (docs/decoder.md, "Speed").
const SPARSE_BELOW: usize = 16;

/// What the pool took at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Ended {
    /// The sample is explained by nothing.
    Unexplained,
    /// An idle run.
    Idle,
    /// A segment of this description.
    Description(usize),
}

/// The pool's record of a forward pass: at each sample, what ended there, where it began,
/// and the pool's cost `F(t)`.
pub(crate) struct Pass {
    pub(crate) ended: Vec<Ended>,
    pub(crate) began: Vec<usize>,
    pub(crate) pool: Vec<f64>,
}

/// A piece of the explanation: samples `first ..= last`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Piece {
    pub(crate) ended: Ended,
    pub(crate) first: usize,
    pub(crate) last: usize,
    /// Its cost (`F(last) - F(first - 1)`).
    pub(crate) cost: f64,
}

/// Samples as the pass reads them: per sample its gradient and position (`T x d`
/// row-major) and weight, and the rest radius the positions are read against.
#[derive(Clone, Copy)]
pub(crate) struct Read<'a> {
    pub(crate) gradients: &'a [f64],
    pub(crate) weights: &'a [f64],
    pub(crate) positions: &'a [f64],
    pub(crate) radius: f64,
}

/// The forward pass over `read`. `allowed[i] == false` removes description `i` (its
/// states are never entered). Fails when `stop` is requested or the per-frame record does
/// not fit in memory.
pub(crate) fn forward(
    model: &Model,
    read: Read<'_>,
    allowed: &[bool],
    stop: &Stop,
) -> Result<Pass> {
    let d = model.n_dims;
    let n = read.weights.len();
    let mut lattice = Lattice::new(model, allowed, read.radius);
    let what = "decoder forward pass (one record per frame)";
    let mut pass = Pass {
        ended: memory::with_capacity(what, &[n])?,
        began: memory::with_capacity(what, &[n])?,
        pool: memory::with_capacity(what, &[n])?,
    };
    for t in 0..n {
        if t % STOP_FRAMES == 0 {
            stop.check()?;
        }
        let at = t * d..(t + 1) * d;
        let sample = (
            &read.gradients[at.clone()],
            read.weights[t],
            &read.positions[at],
        );
        let (best, ended, began) = lattice.step(model, sample);
        pass.ended.push(ended);
        pass.began.push(began);
        pass.pool.push(best);
    }
    Ok(pass)
}

/// The forward pass's state between two samples: every state's cost and segment start,
/// the idle run's, and the pool. [`forward`] steps it over a whole stream; a live stream
/// (`super::stream`) steps it one sample at a time.
///
/// The buffers hold one plane of positions per stay count ([`super::dense`]'s layout). A
/// step visits every state while at least `1 / SPARSE_BELOW` of the positions can be
/// finite, vectorised on the model's instruction set ([`Model::with_instruction_set`]),
/// and only the reachable ones otherwise ([`super::active`]); all give the same bits.
pub(crate) struct Lattice {
    /// What the steps read of the model, per position.
    tables: Tables,
    /// Costs and segment starts after the last sample, and scratch for the next.
    old_v: Vec<f64>,
    old_b: Vec<u64>,
    new_v: Vec<f64>,
    new_b: Vec<u64>,
    /// Per position the cheapest cross-chain edge into it.
    extra_v: Vec<f64>,
    extra_b: Vec<u64>,
    /// `F(t - 1)`.
    pub(super) pool: f64,
    /// The idle run's cost, first sample, and anchor (the position of its last still
    /// sample, or of its first sample before any).
    pub(super) idle: f64,
    pub(super) idle_began: usize,
    anchor: Vec<f64>,
    /// The last sample's position, and the path the idle run drew since its anchor.
    last_at: Vec<f64>,
    path: f64,
    /// The rest radius (the positions' units).
    radius: f64,
    /// Samples stepped.
    pub(super) t: usize,
    /// The positions that may be finite in `old_v` and in `new_v`, scratch for the next,
    /// and what the sparse step reads of the model.
    old_live: Positions,
    new_live: Positions,
    visit: Positions,
    scratch: Positions,
    links: Links,
    /// The instruction set of the dense step.
    arch: Arch,
}

/// A sample index as the buffers hold it.
fn sample_u64(t: usize) -> u64 {
    u64::try_from(t).unwrap_or(u64::MAX) // lossless where usize is at most 64 bits
}

/// The distance between two positions.
fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// One sample: its gradient, weight and position.
pub(crate) type Sample<'a> = (&'a [f64], f64, &'a [f64]);

/// A segment start as the pass records it.
pub(super) fn sample_usize(b: u64) -> usize {
    usize::try_from(b).unwrap_or(usize::MAX) // every start is a sample index, a usize
}

impl Lattice {
    /// Before the first sample, with `allowed` as in [`forward`] and the rest radius
    /// `radius`.
    pub(crate) fn new(model: &Model, allowed: &[bool], radius: f64) -> Self {
        let states = model.n_states;
        let entry: Vec<f64> = (0..states)
            .map(|s| {
                if allowed[model.owner[s]] {
                    model.entry[s]
                } else {
                    BLOCKED
                }
            })
            .collect();
        let positions = states / model.depth;
        let links = Links::new(model, &entry);
        let tables = Tables::new(model, &entry, allowed);
        let old_v = vec![BLOCKED; tables.slots()];
        let old_b = vec![0u64; tables.slots()];
        Self {
            old_live: Positions::new(positions),
            new_live: Positions::new(positions),
            visit: Positions::new(positions),
            scratch: Positions::new(positions),
            links,
            tables,
            new_v: old_v.clone(),
            new_b: old_b.clone(),
            old_v,
            old_b,
            extra_v: vec![BLOCKED; positions],
            extra_b: vec![0u64; positions],
            pool: 0.0,
            idle: BLOCKED,
            idle_began: 0,
            anchor: vec![0.0; model.n_dims],
            last_at: vec![0.0; model.n_dims],
            path: 0.0,
            radius,
            t: 0,
            arch: model.instruction_set.arch().unwrap_or_default(),
        }
    }

    /// Steps over one sample `(g, w, at)` (gradient, weight, position): the pool's `(F(t),
    /// what ended at t, where it began)`.
    pub(crate) fn step(&mut self, model: &Model, sample: Sample<'_>) -> (f64, Ended, usize) {
        let sparse = SPARSE_BELOW * self.old_live.len() < self.tables.positions;
        self.step_as(model, sample, sparse)
    }

    /// [`Lattice::step`], over the reachable positions alone or over every state.
    fn step_as(
        &mut self,
        model: &Model,
        (g, w, at): Sample<'_>,
        sparse: bool,
    ) -> (f64, Ended, usize) {
        let t = self.t;
        if self.pool < self.idle {
            self.idle = self.pool;
            self.idle_began = t;
            self.anchor.copy_from_slice(at);
            self.path = 0.0;
        } else {
            self.path += distance(at, &self.last_at);
        }
        self.last_at.copy_from_slice(at);
        self.idle += model.idle_cost(g, (at, &self.anchor), (self.radius, self.path));
        if w == 0.0 {
            // a still sample: the hand stands here
            self.anchor.copy_from_slice(at);
            self.path = 0.0;
        }
        let pool = self.pool;
        let (mut best, mut ended, mut began) = (pool, Ended::Unexplained, t);
        if self.idle < best {
            (best, ended, began) = (self.idle, Ended::Idle, self.idle_began);
        }
        if sparse {
            let buffers = Buffers {
                old_v: &self.old_v,
                old_b: &self.old_b,
                new_v: &mut self.new_v,
                new_b: &mut self.new_b,
                old_live: &self.old_live,
                new_live: &mut self.new_live,
                entry: &self.tables,
            };
            let exit = active::step(
                model,
                &self.links,
                buffers,
                (&mut self.visit, &mut self.scratch),
                (g, w, sample_u64(t), pool),
            );
            if let Some((v, e)) = exit.filter(|&(v, _)| v < best) {
                best = v;
                ended = Ended::Description(model.owner[e]);
                began = sample_usize(self.new_b[self.tables.slot(e)]);
            }
        } else {
            let (v, e) = self.dense(g, w);
            self.new_live.fill(self.tables.positions);
            if v < best {
                best = v;
                ended = Ended::Description(model.owner[e]);
                began = sample_usize(self.new_b[self.tables.slot(e)]);
            }
        }
        self.pool = best;
        std::mem::swap(&mut self.old_v, &mut self.new_v);
        std::mem::swap(&mut self.old_b, &mut self.new_b);
        std::mem::swap(&mut self.old_live, &mut self.new_live);
        self.t += 1;
        (best, ended, began)
    }

    /// The rest radius the idle state reads positions against.
    pub(crate) fn radius(&self) -> f64 {
        self.radius
    }

    /// Blocks every finite state whose `(cost, segment start)` `keep` refuses (a beam, a
    /// commitment of a live stream), visiting only the positions that may be finite.
    pub(super) fn retain(&mut self, mut keep: impl FnMut(f64, usize) -> bool) {
        self.scratch.clear();
        let positions = self.tables.positions;
        if self.old_live.len() == positions {
            // After a full step every position may be finite: visit the planes' slots in
            // memory order instead of each position's states in turn. The states blocked
            // and kept are the same; `keep` sees them in another order, which its callers
            // do not depend on (a threshold, marks in a set, a memoised walk up a tree).
            for r in 0..self.tables.depth {
                let a = self.tables.at(r, 0);
                let values = &mut self.old_v[a..a + positions];
                let starts = &self.old_b[a..a + positions];
                for (p, (v, &b)) in values.iter_mut().zip(starts).enumerate() {
                    if *v < BLOCKED {
                        if keep(*v, sample_usize(b)) {
                            self.scratch.insert(p);
                        } else {
                            *v = BLOCKED;
                        }
                    }
                }
            }
            std::mem::swap(&mut self.old_live, &mut self.scratch);
            return;
        }
        for p in self.old_live.iter() {
            let mut finite = false;
            for r in 0..self.tables.depth {
                let slot = self.tables.at(r, p);
                let v = &mut self.old_v[slot];
                if *v < BLOCKED && !keep(*v, sample_usize(self.old_b[slot])) {
                    *v = BLOCKED;
                }
                finite |= *v < BLOCKED;
            }
            if finite {
                self.scratch.insert(p);
            }
        }
        std::mem::swap(&mut self.old_live, &mut self.scratch);
    }

    /// The full step over every state, before the pool's choice: the cross-chain edges'
    /// cheapest candidate per target position (scalar, a few per chain), then every
    /// position vectorised ([`super::dense`]). Returns the cheapest exit `(cost, state)`,
    /// the lowest state of equal costs.
    fn dense(&mut self, g: &[f64], w: f64) -> (f64, usize) {
        let Self {
            tables,
            old_v,
            old_b,
            new_v,
            new_b,
            extra_v,
            extra_b,
            pool,
            t,
            arch,
            ..
        } = self;
        for &q in &tables.targets {
            extra_v[q] = BLOCKED;
        }
        for &(from, to, penalty) in &tables.extra {
            let c = old_v[from] + penalty;
            if c < extra_v[to] {
                extra_v[to] = c;
                extra_b[to] = old_b[from];
            }
        }
        arch.dispatch(DenseOp {
            tables,
            old: (old_v, old_b),
            new: (new_v, new_b),
            extra: (extra_v, extra_b),
            g,
            w,
            t: sample_u64(*t),
            pool: *pool,
        })
    }
}

/// The explanation the pass found, in sample order; consecutive unexplained samples and
/// consecutive idle runs are merged.
pub(crate) fn traceback(pass: &Pass) -> Vec<Piece> {
    let mut pieces = Vec::new();
    let mut t = pass.ended.len();
    while t > 0 {
        let last = t - 1;
        let first = pass.began[last];
        let before = if first == 0 {
            0.0
        } else {
            pass.pool[first - 1]
        };
        pieces.push(Piece {
            ended: pass.ended[last],
            first,
            last,
            cost: pass.pool[last] - before,
        });
        t = first;
    }
    pieces.reverse();
    let mut merged: Vec<Piece> = Vec::with_capacity(pieces.len());
    for piece in pieces {
        match merged.last_mut() {
            Some(prev)
                if prev.ended == piece.ended
                    && matches!(piece.ended, Ended::Unexplained | Ended::Idle) =>
            {
                prev.last = piece.last;
                prev.cost += piece.cost;
            }
            _ => merged.push(piece),
        }
    }
    merged
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decoder::DecoderConfig;
    use crate::response::InstructionSet;
    use ndarray::Array2;

    fn model() -> Model {
        let config =
            DecoderConfig::new(0.3, 3.0, 0.3, 2, 2, 0.02, (0.5, 2.0), 0.75, 1.5, 3.0, 0.1).unwrap();
        let line = Array2::from_shape_fn((20, 2), |(_, c)| if c == 0 { 1.0 } else { 0.0 });
        let circle = Array2::from_shape_fn((40, 2), |(j, c)| {
            let a = std::f64::consts::TAU * (j as f64 + 0.5) / 40.0;
            if c == 0 {
                -a.sin()
            } else {
                a.cos()
            }
        });
        Model::new(&[line.view(), circle.view()], &[0, 1], &config).unwrap()
    }

    /// Samples along a wandering direction, a tenth of them still, with positions that
    /// wander too (for the idle state's anchor).
    fn samples(n: usize, mut seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut next = move || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut g, mut w, mut at) = (Vec::new(), Vec::new(), Vec::new());
        for t in 0..n {
            let a = 0.05 * t as f64 + 0.3 * next();
            let still = next() < 0.1;
            g.extend(if still {
                [0.0, 0.0]
            } else {
                [a.cos(), a.sin()]
            });
            w.push(if still { 0.0 } else { 1.0 });
            at.extend([a.sin(), 0.1 * (t % 7) as f64]);
        }
        (g, w, at)
    }

    /// Every instruction set this CPU runs steps every state to the scalar step's bits, at
    /// position counts that leave a partial vector, at several depths and skips.
    #[test]
    fn every_instruction_set_gives_the_scalar_steps_bits() {
        let (g, w, at) = samples(400, 11);
        let line = Array2::from_shape_fn((21, 2), |(_, c)| if c == 0 { 1.0 } else { 0.0 });
        let circle = Array2::from_shape_fn((39, 2), |(j, c)| {
            let a = std::f64::consts::TAU * (j as f64 + 0.5) / 39.0;
            if c == 0 {
                -a.sin()
            } else {
                a.cos()
            }
        });
        let mut tails = 0;
        for (stays, skip) in [(1, 1), (0, 0), (3, 2)] {
            let config = DecoderConfig::new(
                0.3,
                3.0,
                0.3,
                stays,
                skip,
                0.02,
                (0.5, 2.0),
                0.75,
                1.5,
                3.0,
                0.1,
            )
            .unwrap();
            let scalar = Model::new(&[line.view(), circle.view()], &[0, 1], &config)
                .unwrap()
                .with_instruction_set(InstructionSet::Scalar)
                .unwrap();
            tails += usize::from((scalar.n_states / scalar.depth) % 8 != 0);
            let allowed = vec![true; scalar.descriptions.len()];
            for set in [
                InstructionSet::Best,
                InstructionSet::Avx2,
                InstructionSet::Avx512,
            ] {
                let Some(model) = scalar.clone().with_instruction_set(set) else {
                    continue; // not on this CPU
                };
                let (mut a, mut b) = (
                    Lattice::new(&scalar, &allowed, 0.5),
                    Lattice::new(&model, &allowed, 0.5),
                );
                for t in 0..w.len() {
                    let sample = (&g[2 * t..2 * t + 2], w[t], &at[2 * t..2 * t + 2]);
                    assert_eq!(
                        a.step_as(&scalar, sample, false),
                        b.step_as(&model, sample, false)
                    );
                    let bits =
                        |l: &Lattice| -> Vec<u64> { l.old_v.iter().map(|v| v.to_bits()).collect() };
                    assert_eq!(bits(&a), bits(&b), "{set:?} t {t}");
                    assert_eq!(a.old_b, b.old_b, "{set:?} t {t}");
                }
            }
        }
        assert!(tails > 0, "no model left a partial vector");
    }

    #[test]
    fn the_sparse_step_gives_the_full_steps_bits() {
        let model = model();
        let (g, w, at) = samples(300, 7);
        // every description, and each left out (a confidence's pass skips its positions)
        let runs = [None, Some(0), Some(1)]
            .into_iter()
            .flat_map(|out| [f64::INFINITY, 6.0, 2.0].map(|beam| (out, beam)));
        for (out, beam) in runs {
            let allowed: Vec<bool> = model
                .descriptions
                .iter()
                .map(|d| Some(d.description) != out)
                .collect();
            let (mut full, mut sparse) = (
                Lattice::new(&model, &allowed, 0.5),
                Lattice::new(&model, &allowed, 0.5),
            );
            let mut visited_sparse = 0;
            for t in 0..w.len() {
                let sample = (&g[2 * t..2 * t + 2], w[t], &at[2 * t..2 * t + 2]);
                let choose = 2 * sparse.old_live.len() < model.n_states / model.depth;
                visited_sparse += usize::from(choose);
                assert_eq!(
                    full.step_as(&model, sample, false),
                    sparse.step_as(&model, sample, choose)
                );
                for (lattice, prune) in [(&mut full, beam), (&mut sparse, beam)] {
                    let worst = lattice.pool + prune;
                    lattice.retain(|v, _| v <= worst);
                }
                for s in 0..full.old_v.len() {
                    assert_eq!(
                        full.old_v[s].to_bits(),
                        sparse.old_v[s].to_bits(),
                        "t {t} s {s}"
                    );
                    if full.old_v[s] < BLOCKED {
                        assert_eq!(full.old_b[s], sparse.old_b[s], "t {t} s {s}");
                    }
                }
            }
            assert!(visited_sparse > 0, "beam {beam}: the sparse step never ran");
        }
    }
}
