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

use super::active::{self, Buffers, Links, Positions};
use super::model::{Model, BLOCKED};
use crate::error::Result;
use crate::interrupt::Stop;
use crate::memory;

/// Frames between two checks of the caller's [`Stop`] (a few tens of milliseconds).
const STOP_FRAMES: usize = 1024;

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
/// A step visits every state while at least half the positions can be finite, and only
/// the reachable ones otherwise ([`super::active`]); both give the same bits.
pub(crate) struct Lattice {
    /// Per state the cost of entering it from the pool (blocked where not allowed).
    entry: Vec<f64>,
    /// Costs and segment starts after the last sample (`pad` leading blocked slots).
    old_v: Vec<f64>,
    old_b: Vec<usize>,
    new_v: Vec<f64>,
    new_b: Vec<usize>,
    held_v: Vec<f64>,
    held_b: Vec<usize>,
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
    /// The model's `(pad, depth)`.
    layout: (usize, usize),
}

impl Lattice {
    /// Before the first sample, with `allowed` as in [`forward`] and the rest radius
    /// `radius`.
    pub(crate) fn new(model: &Model, allowed: &[bool], radius: f64) -> Self {
        let states = model.n_states;
        let pad = model.step.len(); // 1 + max_skip leading slots that stay blocked
        let entry: Vec<f64> = (0..states)
            .map(|s| {
                if allowed[model.owner[s]] {
                    model.entry[s]
                } else {
                    BLOCKED
                }
            })
            .collect();
        let old_v = vec![BLOCKED; pad + states];
        let old_b = vec![0usize; pad + states];
        let positions = states / model.depth;
        let skips = model.advance.len();
        let links = Links::new(model, &entry);
        Self {
            old_live: Positions::new(positions),
            new_live: Positions::new(positions),
            visit: Positions::new(positions),
            scratch: Positions::new(positions),
            links,
            layout: (pad, model.depth),
            entry,
            new_v: old_v.clone(),
            new_b: old_b.clone(),
            old_v,
            old_b,
            held_v: vec![BLOCKED; skips + positions],
            held_b: vec![0usize; skips + positions],
            pool: 0.0,
            idle: BLOCKED,
            idle_began: 0,
            anchor: vec![0.0; model.n_dims],
            last_at: vec![0.0; model.n_dims],
            path: 0.0,
            radius,
            t: 0,
        }
    }

    /// Steps over one sample `(g, w, at)` (gradient, weight, position): the pool's `(F(t),
    /// what ended at t, where it began)`.
    pub(crate) fn step(&mut self, model: &Model, sample: Sample<'_>) -> (f64, Ended, usize) {
        let sparse = 2 * self.old_live.len() < model.n_states / model.depth;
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
        let pad = model.step.len();
        let depth = model.depth;
        let positions = model.n_states / depth;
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
                entry: &self.entry,
            };
            let exit = active::step(
                model,
                &self.links,
                buffers,
                (&mut self.visit, &mut self.scratch),
                (g, w, t, pool),
            );
            if let Some((v, e)) = exit.filter(|&(v, _)| v < best) {
                best = v;
                ended = Ended::Description(model.owner[e]);
                began = self.new_b[pad + e];
            }
        } else {
            self.dense(model, g, w);
            self.new_live.fill(positions);
            for &e in &model.exits {
                if self.new_v[pad + e] < best {
                    best = self.new_v[pad + e];
                    ended = Ended::Description(model.owner[e]);
                    began = self.new_b[pad + e];
                }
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
        let (pad, depth) = self.layout;
        self.scratch.clear();
        for p in self.old_live.iter() {
            let range = pad + p * depth..pad + (p + 1) * depth;
            let mut finite = false;
            for (v, &b) in self.old_v[range.clone()].iter_mut().zip(&self.old_b[range]) {
                if *v < BLOCKED && !keep(*v, b) {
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

    /// The full step over every state, before the pool's choice.
    fn dense(&mut self, model: &Model, g: &[f64], w: f64) {
        let t = self.t;
        let pad = model.step.len();
        let depth = model.depth;
        let positions = model.n_states / depth;
        let Self {
            entry,
            old_v,
            old_b,
            new_v,
            new_b,
            held_v,
            held_b,
            pool,
            ..
        } = self;
        step_positions(
            model,
            Frame {
                t,
                pool: *pool,
                entry,
            },
            (old_v, old_b),
            (new_v, new_b),
            (held_v, held_b),
        );
        for &(from, to, penalty) in &model.extra {
            let c = old_v[pad + from] + penalty;
            if c < new_v[pad + to] {
                new_v[pad + to] = c;
                new_b[pad + to] = old_b[pad + from];
            }
        }
        for p in 0..positions {
            let c = model.cost(g, w, p * depth);
            for v in &mut new_v[pad + p * depth..pad + (p + 1) * depth] {
                *v += c;
            }
        }
    }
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

/// The sample being stepped to, as the per-position update needs it.
struct Frame<'a> {
    t: usize,
    pool: f64,
    entry: &'a [f64],
}

/// Every state's best predecessor at one sample, before the sample's cost and the
/// cross-chain edges: the cheapest state of each position (ties to the longest held, as the
/// edges of `Model::graph` are ordered), then each position's first state from those (an
/// advance, a skip or an entry), and each later state from the one before it (a stay).
#[allow(clippy::type_complexity)] // value and segment-start buffers, read and written in pairs
fn step_positions(
    model: &Model,
    frame: Frame<'_>,
    (old_v, old_b): (&[f64], &[usize]),
    (new_v, new_b): (&mut [f64], &mut [usize]),
    (held_v, held_b): (&mut [f64], &mut [usize]),
) {
    let pad = model.step.len();
    let (depth, skips) = (model.depth, model.advance.len());
    let positions = model.n_states / depth;
    let stay = &model.step[0];
    for p in 0..positions {
        let (v, b) = active::held(model, (old_v, old_b), p);
        held_v[skips + p] = v;
        held_b[skips + p] = b;
    }
    for p in 0..positions {
        let (mut v, mut b) = (BLOCKED, 0);
        for (m, advance) in model.advance.iter().enumerate() {
            let c = held_v[skips + p - 1 - m] + advance[p];
            if c < v {
                v = c;
                b = held_b[skips + p - 1 - m];
            }
        }
        let s = p * depth;
        let e = frame.pool + frame.entry[s];
        if e < v {
            v = e;
            b = frame.t;
        }
        new_v[pad + s] = v;
        new_b[pad + s] = b;
        for r in 1..depth {
            new_v[pad + s + r] = old_v[pad + s + r - 1] + stay[s + r];
            new_b[pad + s + r] = old_b[pad + s + r - 1];
        }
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

    #[test]
    fn the_sparse_step_gives_the_full_steps_bits() {
        let model = model();
        let allowed = vec![true; model.descriptions.len()];
        let mut seed = 7u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for beam in [f64::INFINITY, 6.0, 2.0] {
            let (mut full, mut sparse) = (
                Lattice::new(&model, &allowed, 0.5),
                Lattice::new(&model, &allowed, 0.5),
            );
            let mut visited_sparse = 0;
            for t in 0..300 {
                let a = 0.05 * f64::from(t) + 0.3 * next();
                let still = next() < 0.1;
                let g = if still {
                    [0.0, 0.0]
                } else {
                    [a.cos(), a.sin()]
                };
                let w = if still { 0.0 } else { 1.0 };
                let at = [a.sin(), 0.1 * f64::from(t % 7)];
                let choose = 2 * sparse.old_live.len() < model.n_states / model.depth;
                visited_sparse += usize::from(choose);
                assert_eq!(
                    full.step_as(&model, (&g, w, &at), false),
                    sparse.step_as(&model, (&g, w, &at), choose)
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
