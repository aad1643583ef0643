//! The forward pass's full step over every state, vectorised over chain positions.
//!
//! **Layout.** A lattice's costs and segment starts are kept one plane per stay count:
//! state `s` (position `p = s / depth`, held `r = s % depth` samples) is slot
//! `r * stride + skips + p` ([`Tables::slot`]), each plane led by `skips = 1 + max_skip`
//! slots that stay blocked. So every part of a step reads and writes contiguous runs of
//! positions: a position's first state takes the cheapest state of each of the `skips`
//! positions before it (a minimum across planes, read shifted by `1 + m`), a stay is plane
//! `r - 1` added to plane `r`, and a sample's cost is a few multiplies and adds over the
//! positions' gradients (position-major, [`Tables`]). One pass over the positions does it
//! all, so each step streams the cost planes once.
//!
//! **Bits.** Every value is computed with the scalar step's operations in its order: no
//! fused multiply-add, the candidates compared with strict `<` in the order the scalar
//! step tries them (a position's states from the longest held; then advances by skip,
//! the entry, the cross-chain edges), each segment start chosen by the same mask as its
//! cost. Positions of descriptions the lattice does not allow are not visited: they stay
//! blocked, as the full step would leave them. So every instruction set `pulp`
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
    /// `1 + max_skip`: each plane's leading blocked slots.
    pub(super) skips: usize,
    /// Slots per plane (`skips + positions`).
    pub(super) stride: usize,
    /// Gradients, component-major: `grad[c * positions + p]`.
    grad: Vec<f64>,
    /// `||p||^2` per position.
    energy: Vec<f64>,
    /// The chance credit is `kappa (1 + ||p||^2)`, computed so again (the model's bits).
    kappa: f64,
    /// Penalty of advancing from position `p - 1 - m`: `advance[m][p]`.
    advance: Vec<Vec<f64>>,
    /// Per position, the cost of entering its first state from the pool.
    entry: Vec<f64>,
    /// Penalty of a stay (`(p, r - 1) -> (p, r)`), the same for every state.
    warp: f64,
    /// The cross-chain edges `(from slot, to position, penalty)`, in the model's order.
    pub(super) extra: Vec<(usize, usize, f64)>,
    /// The positions they reach, ascending, once each.
    pub(super) targets: Vec<usize>,
    /// Per position `0` where its states are exits, blocked where not.
    exit: Vec<f64>,
    /// The runs `[a, b)` of positions of allowed descriptions, ascending: the others stay
    /// blocked (never entered, no edge from another description), so the step skips them.
    ranges: Vec<(usize, usize)>,
}

impl Tables {
    /// For `model` with `entry` the per-state entry costs in use and `allowed[i]` whether
    /// description `i` may be entered.
    pub(super) fn new(model: &Model, entry: &[f64], allowed: &[bool]) -> Self {
        let depth = model.depth;
        let positions = model.n_states / depth;
        let first = |s_of: &dyn Fn(usize) -> f64| -> Vec<f64> {
            (0..positions).map(|p| s_of(p * depth)).collect()
        };
        let grad = (0..model.n_dims)
            .flat_map(|c| first(&|s| model.grad[c * model.n_states + s]))
            .collect();
        // every stay costs warp_cost (model::Builder::chain)
        debug_assert!((0..model.n_states)
            .filter(|s| s % depth > 0)
            .all(|s| model.step[0][s].to_bits() == model.warp_cost.to_bits()));
        debug_assert!((0..model.n_states).all(
            |s| model.chance[s].to_bits() == (model.kappa * (1.0 + model.energy[s])).to_bits()
        ));
        let skips = model.advance.len();
        let stride = skips + positions;
        let slot = |s: usize| (s % depth) * stride + skips + s / depth;
        // an edge of a description not allowed leaves a blocked state: it is dropped
        let extra: Vec<(usize, usize, f64)> = model
            .extra
            .iter()
            .filter(|&&(from, _, _)| allowed[model.owner[from]])
            .map(|&(from, to, penalty)| {
                // the model links a chain's end only into a position's first state
                debug_assert!(to % depth == 0, "a cross-chain edge into a held state");
                (slot(from), to / depth, penalty)
            })
            .collect();
        let mut ranges: Vec<(usize, usize)> = Vec::new();
        for p in (0..positions).filter(|&p| allowed[model.owner[p * depth]]) {
            match ranges.last_mut() {
                Some((_, b)) if *b == p => *b += 1,
                _ => ranges.push((p, p + 1)),
            }
        }
        let mut targets: Vec<usize> = extra.iter().map(|e| e.1).collect();
        targets.sort_unstable();
        targets.dedup();
        Self {
            positions,
            depth,
            skips,
            stride,
            grad,
            energy: first(&|s| model.energy[s]),
            kappa: model.kappa,
            advance: model.advance.clone(),
            entry: first(&|s| entry[s]),
            warp: model.warp_cost,
            extra,
            targets,
            exit: {
                // a chain is left from whole positions (model::Builder::cyclic, linear)
                let mut exit = vec![BLOCKED; positions];
                for &e in &model.exits {
                    exit[e / depth] = 0.0;
                }
                debug_assert!(
                    model.exits.len() == depth * exit.iter().filter(|&&x| x == 0.0).count()
                );
                exit
            },
            ranges,
        }
    }

    /// The slot of state `s` in a lattice's buffers.
    #[inline]
    pub(super) fn slot(&self, s: usize) -> usize {
        self.at(s % self.depth, s / self.depth)
    }

    /// The slot of position `p` held `r` samples.
    #[inline]
    pub(super) fn at(&self, r: usize, p: usize) -> usize {
        r * self.stride + self.skips + p
    }

    /// Slots of a lattice's buffers.
    pub(super) fn slots(&self) -> usize {
        self.depth * self.stride
    }

    /// Per position the entry cost of its first state.
    pub(super) fn entry(&self, p: usize) -> f64 {
        self.entry[p]
    }
}

/// One sample's full step: reads the last costs and segment starts, writes the new ones.
pub(super) struct DenseOp<'a> {
    pub(super) tables: &'a Tables,
    pub(super) old: Buffers<'a>,
    pub(super) new: (&'a mut [f64], &'a mut [u64]),
    /// Per position the cheapest cross-chain edge into it (blocked: none).
    pub(super) extra: Buffers<'a>,
    /// The sample, its weight, its index and the pool before it.
    pub(super) g: &'a [f64],
    pub(super) w: f64,
    pub(super) t: u64,
    pub(super) pool: f64,
}

/// Costs and segment starts, read together.
type Buffers<'a> = (&'a [f64], &'a [u64]);

/// Whether exit `(cost, state)` `a` comes before `b`: cheaper, or as cheap and lower.
fn cheaper(a: (f64, f64), b: (f64, f64)) -> bool {
    a.partial_cmp(&b) == Some(std::cmp::Ordering::Less)
}

/// `0, 1, 2, ...`: lane offsets.
const IOTA: [f64; 16] = [
    0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0,
];

/// The cheapest exit so far in each lane: its cost and state (an exact integer). A lane
/// visits its states in ascending order, so a strict `<` keeps the lowest state of equal
/// costs.
struct Exit<S: Simd> {
    v: S::f64s,
    state: S::f64s,
}

impl<S: Simd> Exit<S> {
    fn new(simd: S) -> Self {
        Self {
            v: simd.splat_f64s(BLOCKED),
            state: simd.splat_f64s(0.0),
        }
    }

    /// The cheapest `(cost, state)` of the lanes, the lowest state of equal costs.
    fn reduce(&self, lanes: usize) -> (f64, f64) {
        let (mut v, mut state) = ([0.0; 16], [0.0; 16]);
        store::<S>(&mut v[..lanes], 0, self.v);
        store::<S>(&mut state[..lanes], 0, self.state);
        let mut best = (BLOCKED, 0.0);
        for (&v, &state) in v[..lanes].iter().zip(&state[..lanes]) {
            if cheaper((v, state), best) {
                best = (v, state);
            }
        }
        best
    }
}

impl WithSimd for DenseOp<'_> {
    /// The cheapest exit after the sample `(cost, state)`, the lowest state of equal
    /// costs (a blocked cost: none).
    type Output = (f64, usize);
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> (f64, usize) {
        let Self {
            tables,
            old,
            new,
            extra,
            g,
            w,
            t,
            pool,
        } = self;
        let sample = Sample {
            g,
            w,
            t,
            pool,
            energy: g.iter().fold(0.0, |e, gc| e + gc * gc),
        };
        let (new_v, new_b) = new;
        let (mut exit, mut tail) = (Exit::new(simd), Exit::new(Scalar::new()));
        let lanes = S::F64_LANES;
        for &(a, b) in &tables.ranges {
            let full = b - (b - a) % lanes;
            // the default depth and skips compiled as constants (0: read from the tables)
            macro_rules! shapes {
                ($(($depth:literal, $skips:literal)),*) => {
                    match (tables.depth, tables.skips) {
                        $(($depth, $skips) => {
                            for p in (a..full).step_by(lanes) {
                                let new = (&mut *new_v, &mut *new_b);
                                let (sample, at) = (&sample, (p, &mut exit));
                                update::<S, $depth, $skips>(simd, tables, sample, (old, extra), new, at);
                            }
                        })*
                        _ => {
                            for p in (a..full).step_by(lanes) {
                                let new = (&mut *new_v, &mut *new_b);
                                let (sample, at) = (&sample, (p, &mut exit));
                                update::<S, 0, 0>(simd, tables, sample, (old, extra), new, at);
                            }
                        }
                    }
                };
            }
            shapes!((2, 2));
            for p in full..b {
                let new = (&mut *new_v, &mut *new_b);
                let at = (p, &mut tail);
                update::<Scalar, 0, 0>(Scalar::new(), tables, &sample, (old, extra), new, at);
            }
        }
        let (a, b) = (exit.reduce(S::F64_LANES), tail.reduce(1));
        let (v, state) = if cheaper(b, a) { b } else { a };
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // a state index
        (v, state as usize)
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

/// Positions `p ..` (one vector) after the sample: the first state from the advances
/// (each from the cheapest state of its source, ties to the longest held), the entry and
/// the cross-chain edges, each later state from the one before it, then the sample's cost
/// on every state; the exits among them into `exit`.
#[inline(always)]
fn update<S: Simd, const DEPTH: usize, const SKIPS: usize>(
    simd: S,
    tables: &Tables,
    sample: &Sample<'_>,
    (old, extra): (Buffers<'_>, Buffers<'_>),
    (new_v, new_b): (&mut [f64], &mut [u64]),
    (p, exit): (usize, &mut Exit<S>),
) {
    let n = tables.positions;
    let depth = if DEPTH == 0 { tables.depth } else { DEPTH };
    let skips = if SKIPS == 0 { tables.skips } else { SKIPS };
    let at = |r: usize, p: usize| r * tables.stride + skips + p;
    // the cost, as `Model::cost` computes it: ||g||^2 + ||p||^2 - 2 g.p - w chance
    let mut cross = simd.splat_f64s(0.0);
    for (c, &gc) in sample.g.iter().enumerate() {
        let grad = load::<S>(&tables.grad, c * n + p);
        cross = simd.add_f64s(cross, simd.mul_f64s(simd.splat_f64s(gc), grad));
    }
    let energy = load::<S>(&tables.energy, p);
    let distance = simd.sub_f64s(
        simd.add_f64s(simd.splat_f64s(sample.energy), energy),
        simd.mul_f64s(simd.splat_f64s(2.0), cross),
    );
    let chance = simd.mul_f64s(
        simd.splat_f64s(tables.kappa),
        simd.add_f64s(simd.splat_f64s(1.0), energy),
    );
    let cost = simd.sub_f64s(distance, simd.mul_f64s(simd.splat_f64s(sample.w), chance));
    let (mut v, mut b) = (simd.splat_f64s(BLOCKED), simd.splat_u64s(0));
    for (m, advance) in tables.advance[..skips].iter().enumerate() {
        // the cheapest state of positions `p - 1 - m ..` (a leading pad where p <= m)
        let from = at(depth - 1, p) - 1 - m;
        let (mut h, mut hb) = (load::<S>(old.0, from), load_u::<S>(old.1, from));
        for r in (0..depth - 1).rev() {
            let from = at(r, p) - 1 - m;
            let c = load::<S>(old.0, from);
            let take = simd.less_than_f64s(c, h);
            h = simd.select_f64s(take, c, h);
            hb = simd.select_u64s(take, load_u::<S>(old.1, from), hb);
        }
        let c = simd.add_f64s(h, load::<S>(advance, p));
        let take = simd.less_than_f64s(c, v);
        v = simd.select_f64s(take, c, v);
        b = simd.select_u64s(take, hb, b);
    }
    let e = simd.add_f64s(simd.splat_f64s(sample.pool), load::<S>(&tables.entry, p));
    let take = simd.less_than_f64s(e, v);
    v = simd.select_f64s(take, e, v);
    b = simd.select_u64s(take, simd.splat_u64s(sample.t), b);
    let x = load::<S>(extra.0, p);
    let take = simd.less_than_f64s(x, v);
    v = simd.select_f64s(take, x, v);
    b = simd.select_u64s(take, load_u::<S>(extra.1, p), b);
    let first = at(0, p);
    let v = simd.add_f64s(v, cost);
    store::<S>(new_v, first, v);
    store_u::<S>(new_b, first, b);
    // the states of lane u are (p + u) depth + r
    let is_exit = simd.less_than_f64s(load::<S>(&tables.exit, p), simd.splat_f64s(1.0));
    #[allow(clippy::cast_precision_loss)] // state indices are far below 2^52
    let state = simd.mul_f64s(
        simd.add_f64s(load::<S>(&IOTA, 0), simd.splat_f64s(p as f64)),
        simd.splat_f64s(depth as f64),
    );
    let mut keep = |v: S::f64s, r: usize| {
        let take = simd.and_m64s(is_exit, simd.less_than_f64s(v, exit.v));
        exit.v = simd.select_f64s(take, v, exit.v);
        #[allow(clippy::cast_precision_loss)] // below 17
        let state = simd.add_f64s(state, simd.splat_f64s(r as f64));
        exit.state = simd.select_f64s(take, state, exit.state);
    };
    keep(v, 0);
    let warp = simd.splat_f64s(tables.warp);
    for r in 1..depth {
        let (to, from) = (at(r, p), at(r - 1, p));
        let stayed = simd.add_f64s(load::<S>(old.0, from), warp);
        let v = simd.add_f64s(stayed, cost);
        store::<S>(new_v, to, v);
        store_u::<S>(new_b, to, load_u::<S>(old.1, from));
        keep(v, r);
    }
}
