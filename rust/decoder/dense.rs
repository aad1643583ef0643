//! The forward pass's full step over every state, vectorised over chain positions.
//!
//! **Layout.** A lattice's costs and segment starts are kept one plane per stay count:
//! state `s` (position `p = s / depth`, held `r = s % depth` samples) is slot
//! `r * positions + p` ([`Tables::slot`]). So every part of a step reads and writes
//! contiguous runs of positions: a position's cheapest state is a minimum across planes,
//! its first state's advances are the held minima shifted by `1 + m`, a stay is plane
//! `r - 1` added to plane `r`, and a sample's cost is a few multiplies and adds over the
//! positions' gradients (position-major, [`Tables`]).
//!
//! **Bits.** Every value is computed with the scalar step's operations in its order: no
//! fused multiply-add, the candidates compared with strict `<` in the order the scalar
//! step tries them (stay, advances by skip, entry, then the cross-chain edges), each
//! segment start chosen by the same mask as its cost. So every instruction set `pulp`
//! dispatches to ([`crate::response::InstructionSet`]) gives the scalar step's bits, and
//! those of [`super::active`]'s sparse step, which computes each visited position the same
//! way one at a time.
//!
//! **Cross-chain edges** (lap ends and wraps) reach only a position's first state. Their
//! cheapest candidate per target position is taken first, in the model's order (ties to
//! the earlier edge), and compared after the entry: the same result as trying them one by
//! one after it, since taking the first strict minimum is associative.

// pulp's target-feature dispatch reaches the kernel only through `#[inline(always)]`
// functions: inlining is what compiles them for AVX-512 / AVX2.
#![allow(clippy::inline_always)]

use pulp::{Scalar, Simd, WithSimd};

use super::model::{Model, BLOCKED};

/// What the dense step reads of the model, per position (and the lattice's entries).
pub(super) struct Tables {
    pub(super) positions: usize,
    pub(super) depth: usize,
    /// `1 + max_skip`: the held minima carry this many leading blocked slots.
    pub(super) skips: usize,
    /// Gradients, component-major: `grad[c * positions + p]`.
    grad: Vec<f64>,
    /// `||p||^2` per position.
    energy: Vec<f64>,
    /// The chance credit `kappa (1 + ||p||^2)` per position.
    chance: Vec<f64>,
    /// Penalty of advancing from position `p - 1 - m`: `advance[m][p]`.
    advance: Vec<Vec<f64>>,
    /// Per position, the cost of entering its first state from the pool.
    entry: Vec<f64>,
    /// Penalty of the stay into `(p, r)`, `r >= 1`: `stay[(r - 1) * positions + p]`.
    stay: Vec<f64>,
    /// The cross-chain edges `(from slot, to position, penalty)`, in the model's order.
    pub(super) extra: Vec<(usize, usize, f64)>,
    /// The positions they reach, ascending, once each.
    pub(super) targets: Vec<usize>,
    /// The exit states `(slot, state)`, ascending by state.
    pub(super) exits: Vec<(usize, usize)>,
}

impl Tables {
    /// For `model` with `entry` the per-state entry costs in use.
    pub(super) fn new(model: &Model, entry: &[f64]) -> Self {
        let depth = model.depth;
        let positions = model.n_states / depth;
        let first = |s_of: &dyn Fn(usize) -> f64| -> Vec<f64> {
            (0..positions).map(|p| s_of(p * depth)).collect()
        };
        let grad = (0..model.n_dims)
            .flat_map(|c| first(&|s| model.grad[c * model.n_states + s]))
            .collect();
        let stay = (1..depth)
            .flat_map(|r| first(&|s| model.step[0][s + r]))
            .collect();
        let slot = |s: usize| (s % depth) * positions + s / depth;
        let extra: Vec<(usize, usize, f64)> = model
            .extra
            .iter()
            .map(|&(from, to, penalty)| {
                // the model links a chain's end only into a position's first state
                debug_assert!(to % depth == 0, "a cross-chain edge into a held state");
                (slot(from), to / depth, penalty)
            })
            .collect();
        let mut targets: Vec<usize> = extra.iter().map(|e| e.1).collect();
        targets.sort_unstable();
        targets.dedup();
        Self {
            positions,
            depth,
            skips: model.advance.len(),
            grad,
            energy: first(&|s| model.energy[s]),
            chance: first(&|s| model.chance[s]),
            advance: model.advance.clone(),
            entry: first(&|s| entry[s]),
            stay,
            extra,
            targets,
            exits: model.exits.iter().map(|&e| (slot(e), e)).collect(),
        }
    }

    /// The slot of state `s` in a lattice's buffers.
    #[inline]
    pub(super) fn slot(&self, s: usize) -> usize {
        (s % self.depth) * self.positions + s / self.depth
    }

    /// Per position the entry cost of its first state.
    pub(super) fn entry(&self, p: usize) -> f64 {
        self.entry[p]
    }
}

/// One sample's full step: reads the last costs and segment starts, writes the new ones.
pub(super) struct DenseOp<'a> {
    pub(super) tables: &'a Tables,
    pub(super) old: (&'a [f64], &'a [u64]),
    pub(super) new: (&'a mut [f64], &'a mut [u64]),
    /// Scratch: each position's cheapest state, after `skips` blocked slots.
    pub(super) held: (&'a mut [f64], &'a mut [u64]),
    /// Per position the cheapest cross-chain edge into it (blocked: none).
    pub(super) extra: (&'a [f64], &'a [u64]),
    /// The sample, its weight, its index and the pool before it.
    pub(super) g: &'a [f64],
    pub(super) w: f64,
    pub(super) t: u64,
    pub(super) pool: f64,
}

impl WithSimd for DenseOp<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let Self {
            tables,
            old,
            new,
            held,
            extra,
            g,
            w,
            t,
            pool,
        } = self;
        let n = tables.positions;
        let lanes = S::F64_LANES;
        let full = n - n % lanes;
        let (held_v, held_b) = held;
        for p in (0..full).step_by(lanes) {
            cheapest(simd, tables, old, (&mut *held_v, &mut *held_b), p);
        }
        for p in full..n {
            cheapest(Scalar::new(), tables, old, (&mut *held_v, &mut *held_b), p);
        }
        let sample = Sample {
            g,
            w,
            t,
            pool,
            energy: g.iter().fold(0.0, |e, gc| e + gc * gc),
        };
        let (held, (new_v, new_b)) = ((&*held_v, &*held_b), new);
        for p in (0..full).step_by(lanes) {
            update(simd, tables, &sample, (old, held, extra), (new_v, new_b), p);
        }
        for p in full..n {
            update(
                Scalar::new(),
                tables,
                &sample,
                (old, held, extra),
                (new_v, new_b),
                p,
            );
        }
    }
}

/// The sample as every position's update reads it; `energy` is `||g||^2`, summed as
/// [`Model::cost`] sums it.
struct Sample<'a> {
    g: &'a [f64],
    w: f64,
    t: u64,
    pool: f64,
    energy: f64,
}

#[inline(always)]
fn load<S: Simd>(slice: &[f64], at: usize) -> S::f64s {
    S::as_simd_f64s(&slice[at..at + S::F64_LANES]).0[0]
}

#[inline(always)]
fn load_u<S: Simd>(slice: &[u64], at: usize) -> S::u64s {
    S::as_simd_u64s(&slice[at..at + S::F64_LANES]).0[0]
}

#[inline(always)]
fn store<S: Simd>(slice: &mut [f64], at: usize, value: S::f64s) {
    S::as_mut_simd_f64s(&mut slice[at..at + S::F64_LANES]).0[0] = value;
}

#[inline(always)]
fn store_u<S: Simd>(slice: &mut [u64], at: usize, value: S::u64s) {
    S::as_mut_simd_u64s(&mut slice[at..at + S::F64_LANES]).0[0] = value;
}

/// The cheapest state of positions `p ..` (one vector), ties to the longest held: the
/// last plane first, an earlier one only when strictly cheaper.
#[inline(always)]
fn cheapest<S: Simd>(
    simd: S,
    tables: &Tables,
    (old_v, old_b): (&[f64], &[u64]),
    (held_v, held_b): (&mut [f64], &mut [u64]),
    p: usize,
) {
    let n = tables.positions;
    let last = (tables.depth - 1) * n + p;
    let (mut v, mut b) = (load::<S>(old_v, last), load_u::<S>(old_b, last));
    for r in (0..tables.depth - 1).rev() {
        let (c, cb) = (load::<S>(old_v, r * n + p), load_u::<S>(old_b, r * n + p));
        let take = simd.less_than_f64s(c, v);
        v = simd.select_f64s(take, c, v);
        b = simd.select_u64s(take, cb, b);
    }
    store::<S>(held_v, tables.skips + p, v);
    store_u::<S>(held_b, tables.skips + p, b);
}

/// Positions `p ..` (one vector) after the sample: the first state from the advances,
/// the entry and the cross-chain edges, each later state from the one before it, then the
/// sample's cost on every state.
#[inline(always)]
#[allow(clippy::type_complexity)] // value and segment-start buffers, read in pairs
fn update<S: Simd>(
    simd: S,
    tables: &Tables,
    sample: &Sample<'_>,
    (old, held, extra): ((&[f64], &[u64]), (&[f64], &[u64]), (&[f64], &[u64])),
    (new_v, new_b): (&mut [f64], &mut [u64]),
    p: usize,
) {
    let (n, skips) = (tables.positions, tables.skips);
    // the cost, as `Model::cost` computes it: ||g||^2 + ||p||^2 - 2 g.p - w chance
    let mut cross = simd.splat_f64s(0.0);
    for (c, &gc) in sample.g.iter().enumerate() {
        let grad = load::<S>(&tables.grad, c * n + p);
        cross = simd.add_f64s(cross, simd.mul_f64s(simd.splat_f64s(gc), grad));
    }
    let distance = simd.sub_f64s(
        simd.add_f64s(simd.splat_f64s(sample.energy), load::<S>(&tables.energy, p)),
        simd.mul_f64s(simd.splat_f64s(2.0), cross),
    );
    let cost = simd.sub_f64s(
        distance,
        simd.mul_f64s(simd.splat_f64s(sample.w), load::<S>(&tables.chance, p)),
    );
    let (mut v, mut b) = (simd.splat_f64s(BLOCKED), simd.splat_u64s(0));
    for (m, advance) in tables.advance.iter().enumerate() {
        let from = skips + p - 1 - m;
        let c = simd.add_f64s(load::<S>(held.0, from), load::<S>(advance, p));
        let take = simd.less_than_f64s(c, v);
        v = simd.select_f64s(take, c, v);
        b = simd.select_u64s(take, load_u::<S>(held.1, from), b);
    }
    let e = simd.add_f64s(simd.splat_f64s(sample.pool), load::<S>(&tables.entry, p));
    let take = simd.less_than_f64s(e, v);
    v = simd.select_f64s(take, e, v);
    b = simd.select_u64s(take, simd.splat_u64s(sample.t), b);
    let x = load::<S>(extra.0, p);
    let take = simd.less_than_f64s(x, v);
    v = simd.select_f64s(take, x, v);
    b = simd.select_u64s(take, load_u::<S>(extra.1, p), b);
    store::<S>(new_v, p, simd.add_f64s(v, cost));
    store_u::<S>(new_b, p, b);
    for r in 1..tables.depth {
        let (to, from) = (r * n + p, (r - 1) * n + p);
        let stayed = simd.add_f64s(
            load::<S>(old.0, from),
            load::<S>(&tables.stay, (r - 1) * n + p),
        );
        store::<S>(new_v, to, simd.add_f64s(stayed, cost));
        store_u::<S>(new_b, to, load_u::<S>(old.1, from));
    }
}
