//! The forward pass's step over the positions that can hold a finite cost, and only those.
//!
//! A position (the `depth` states of one chain position) has a finite cost after a sample
//! only if it was entered from the pool at that sample, or one of its predecessors (itself,
//! by a stay; the `1 + max_skip` positions before it; the sources of its cross-chain edges)
//! had one before it. A pass that has just begun, a pass over a few samples (a segment's
//! confidence), and a pass whose hypotheses a beam drops (a live stream), reach a small
//! part of the model; there the step visits the positions reachable from the finite ones,
//! and every other state keeps its blocked cost. The costs, segment starts and the pool's
//! choice are those of the full step bit for bit: each visited position is updated with
//! the full step's arithmetic, comparisons in its order, and every position not visited is
//! one the full step leaves blocked.
//!
//! The positions that may be finite are a bit set per cost buffer (a superset: a position
//! whose states were all blocked since, by a beam, is dropped at the next step).

use super::dense::Tables;
use super::model::{Model, BLOCKED};

/// A set of positions, one bit each.
#[derive(Clone)]
pub(super) struct Positions {
    words: Vec<u64>,
}

impl Positions {
    /// The empty set over `n` positions.
    pub(super) fn new(n: usize) -> Self {
        Self {
            words: vec![0; n.div_ceil(64)],
        }
    }

    pub(super) fn insert(&mut self, p: usize) {
        self.words[p / 64] |= 1 << (p % 64);
    }

    pub(super) fn contains(&self, p: usize) -> bool {
        self.words[p / 64] & (1 << (p % 64)) != 0
    }

    pub(super) fn clear(&mut self) {
        self.words.fill(0);
    }

    /// Every position of `n`.
    pub(super) fn fill(&mut self, n: usize) {
        self.words.fill(u64::MAX);
        if n % 64 != 0 {
            if let Some(last) = self.words.last_mut() {
                *last = (1 << (n % 64)) - 1;
            }
        }
    }

    pub(super) fn len(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    pub(super) fn union_with(&mut self, other: &Self) {
        for (w, o) in self.words.iter_mut().zip(&other.words) {
            *w |= o;
        }
    }

    /// The positions in `self` and not in `other`, ascending.
    pub(super) fn minus<'a>(&'a self, other: &'a Self) -> impl Iterator<Item = usize> + 'a {
        ones(self.words.iter().zip(&other.words).map(|(a, b)| a & !b))
    }

    /// The positions, ascending.
    pub(super) fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        ones(self.words.iter().copied())
    }
}

/// The set bits of a sequence of words, ascending.
fn ones(words: impl Iterator<Item = u64>) -> impl Iterator<Item = usize> {
    words.enumerate().flat_map(|(i, mut w)| {
        std::iter::from_fn(move || {
            (w != 0).then(|| {
                let bit = w.trailing_zeros() as usize;
                w &= w - 1;
                i * 64 + bit
            })
        })
    })
}

/// What the sparse step reads of the model beyond its tables: the cross-chain edges by
/// the position they leave and by the one they reach (in the model's order), and which
/// states are exits.
pub(super) struct Links {
    /// `from_start[p] .. from_start[p + 1]` index `from_targets`: the positions edges from
    /// position `p` reach.
    from_start: Vec<usize>,
    from_targets: Vec<usize>,
    /// `into_start[q] .. into_start[q + 1]` index `into`: the edges into position `q`.
    into_start: Vec<usize>,
    into: Vec<(usize, usize, f64)>,
    pub(super) is_exit: Vec<bool>,
    /// The positions with a finite entry.
    pub(super) entries: Positions,
}

/// Bucket offsets of `keys` (each `< n`), and the items in key order (stable).
fn buckets<T: Copy>(n: usize, items: &[(usize, T)]) -> (Vec<usize>, Vec<T>) {
    let mut start = vec![0usize; n + 1];
    for &(k, _) in items {
        start[k + 1] += 1;
    }
    for p in 0..n {
        start[p + 1] += start[p];
    }
    let mut next = start.clone();
    let mut out: Vec<Option<T>> = vec![None; items.len()];
    for &(k, item) in items {
        out[next[k]] = Some(item);
        next[k] += 1;
    }
    (start, out.into_iter().flatten().collect())
}

impl Links {
    /// For `model` with `entry` the per-state entry costs in use.
    pub(super) fn new(model: &Model, entry: &[f64]) -> Self {
        let depth = model.depth;
        let positions = model.n_states / depth;
        let from: Vec<(usize, usize)> = model
            .extra
            .iter()
            .map(|&(f, t, _)| (f / depth, t / depth))
            .collect();
        let (from_start, from_targets) = buckets(positions, &from);
        let into: Vec<(usize, (usize, usize, f64))> =
            model.extra.iter().map(|&e| (e.1 / depth, e)).collect();
        let (into_start, into) = buckets(positions, &into);
        let mut is_exit = vec![false; model.n_states];
        for &e in &model.exits {
            is_exit[e] = true;
        }
        let mut entries = Positions::new(positions);
        for p in 0..positions {
            if entry[p * depth] < BLOCKED {
                entries.insert(p);
            }
        }
        Self {
            from_start,
            from_targets,
            into_start,
            into,
            is_exit,
            entries,
        }
    }
}

/// The buffers one step reads and writes (in [`super::dense`]'s layout).
pub(super) struct Buffers<'a> {
    pub(super) old_v: &'a [f64],
    pub(super) old_b: &'a [u64],
    pub(super) new_v: &'a mut [f64],
    pub(super) new_b: &'a mut [u64],
    /// Positions that may be finite in `old_v`, and in `new_v` before the step (after it:
    /// the positions the step left finite).
    pub(super) old_live: &'a Positions,
    pub(super) new_live: &'a mut Positions,
    /// The lattice's tables: the layout and the entry costs in use.
    pub(super) entry: &'a Tables,
}

/// The positions the step visits: every live position with a finite state, its
/// successors, the targets of its cross-chain edges, and every entry.
fn reachable(links: &Links, buf: &Buffers<'_>, out: &mut Positions) {
    let tables = buf.entry;
    let (positions, depth, skips) = (tables.positions, tables.depth, tables.skips);
    out.clear();
    for p in buf.old_live.iter() {
        if (0..depth).all(|r| buf.old_v[tables.at(r, p)] >= BLOCKED) {
            continue;
        }
        for q in p..(p + 1 + skips).min(positions) {
            out.insert(q);
        }
        for &q in &links.from_targets[links.from_start[p]..links.from_start[p + 1]] {
            out.insert(q);
        }
    }
    out.union_with(&links.entries);
}

/// The cheapest state of position `p` in `old` (ties to the longest held).
fn held(tables: &Tables, (old_v, old_b): (&[f64], &[u64]), p: usize) -> (f64, u64) {
    let last = tables.at(tables.depth - 1, p);
    let (mut v, mut b) = (old_v[last], old_b[last]);
    for r in (0..tables.depth - 1).rev() {
        let slot = tables.at(r, p);
        if old_v[slot] < v {
            v = old_v[slot];
            b = old_b[slot];
        }
    }
    (v, b)
}

/// Steps the positions that can be finite over sample `g` of weight `w` at sample `t`
/// with pool `pool`; `visit` and `live` are scratch. Returns the cheapest exit `(cost,
/// state)`, the lowest state among equal costs.
pub(super) fn step(
    model: &Model,
    links: &Links,
    buf: Buffers<'_>,
    (visit, live): (&mut Positions, &mut Positions),
    (g, w, t, pool): (&[f64], f64, u64, f64),
) -> Option<(f64, usize)> {
    reachable(links, &buf, visit);
    live.clear();
    let Buffers {
        old_v,
        old_b,
        new_v,
        new_b,
        old_live,
        new_live,
        entry: tables,
    } = buf;
    let depth = tables.depth;
    // what the buffer held two samples ago and is not visited now becomes blocked
    for p in new_live.minus(visit) {
        for r in 0..depth {
            new_v[tables.at(r, p)] = BLOCKED;
        }
    }
    let stay = &model.step[0];
    let mut exit: Option<(f64, usize)> = None;
    for q in visit.iter() {
        let s = q * depth;
        let (mut v, mut b) = (BLOCKED, 0);
        for (m, advance) in model.advance.iter().enumerate() {
            let Some(from) = q.checked_sub(1 + m) else {
                break;
            };
            if !old_live.contains(from) {
                continue; // every state of it is blocked
            }
            let (h, hb) = held(tables, (old_v, old_b), from);
            let c = h + advance[q];
            if c < v {
                v = c;
                b = hb;
            }
        }
        let e = pool + tables.entry(q);
        if e < v {
            v = e;
            b = t;
        }
        new_v[tables.at(0, q)] = v;
        new_b[tables.at(0, q)] = b;
        for r in 1..depth {
            let (to, from) = (tables.at(r, q), tables.at(r - 1, q));
            new_v[to] = old_v[from] + stay[s + r];
            new_b[to] = old_b[from];
        }
        for &(from, to, penalty) in &links.into[links.into_start[q]..links.into_start[q + 1]] {
            let (from, to) = (tables.slot(from), tables.slot(to));
            let c = old_v[from] + penalty;
            if c < new_v[to] {
                new_v[to] = c;
                new_b[to] = old_b[from];
            }
        }
        let c = model.cost(g, w, s);
        let mut finite = false;
        for r in 0..depth {
            let v = &mut new_v[tables.at(r, q)];
            *v += c;
            finite |= *v < BLOCKED;
            if links.is_exit[s + r] && exit.is_none_or(|(best, _)| *v < best) {
                exit = Some((*v, s + r));
            }
        }
        if finite {
            live.insert(q);
        }
    }
    std::mem::swap(new_live, live);
    exit
}
