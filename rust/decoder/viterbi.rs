//! One-pass dynamic programming over the model's states (Ney 1984's connected-template
//! recognition): the cheapest explanation of a gradient stream as a sequence of description
//! segments, idle runs and unexplained frames.
//!
//! `D_s(t)` is the cheapest cost of frames `0 ..= t` with frame `t` on state `s`;
//! `F(t)` (the pool) the cheapest cost of frames `0 ..= t` ending between segments:
//!
//! ```text
//! F(-1) = 0
//! D_s(t) = cost(g_t, s) + min( D_s(t-1) + warp,                      stay
//!                              D_{s-1-m}(t-1) + m warp  (m <= max_skip, inside a chain),
//!                              F(t-1) + segment_cost    (s an entry state) )
//! I(t)   = ||g_t||^2 - kappa + min(I(t-1), F(t-1))                    idle
//! F(t)   = min( F(t-1) + 0 (unexplained), I(t), min_{s exit} D_s(t) )
//! ```
//!
//! Each state carries the first frame of the segment it is in, so the traceback needs only
//! the pool's choice per frame (`O(T)` memory: which description, idle or nothing ended at
//! `t`, and where it began); the alignment inside a segment is recovered afterwards
//! ([`super::align`]). Ties go to the earlier candidate in the order written above (stay,
//! then advance, then skips, then entry; unexplained, then idle, then exits by state), so
//! the result is deterministic.

use super::model::{Model, BLOCKED};

/// What the pool took at a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Ended {
    /// The frame is explained by nothing.
    Unexplained,
    /// An idle run.
    Idle,
    /// A segment of this description.
    Description(usize),
}

/// The pool's record of a forward pass: at each frame, what ended there, where it began,
/// and the pool's cost `F(t)`.
pub(crate) struct Pass {
    pub(crate) ended: Vec<Ended>,
    pub(crate) began: Vec<usize>,
    pub(crate) pool: Vec<f64>,
}

/// A piece of the explanation: frames `first ..= last`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Piece {
    pub(crate) ended: Ended,
    pub(crate) first: usize,
    pub(crate) last: usize,
    /// Its cost (`F(last) - F(first - 1)`).
    pub(crate) cost: f64,
}

/// The forward pass over `gradients` (`T x d` row-major). `allowed[i] == false` removes
/// description `i` (its states are never entered).
pub(crate) fn forward(model: &Model, gradients: &[f64], allowed: &[bool]) -> Pass {
    let d = model.n_dims;
    let n = gradients.len() / d;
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
    let mut old_v = vec![BLOCKED; pad + states];
    let mut old_b = vec![0usize; pad + states];
    let mut new_v = old_v.clone();
    let mut new_b = old_b.clone();
    let mut pass = Pass {
        ended: Vec::with_capacity(n),
        began: Vec::with_capacity(n),
        pool: Vec::with_capacity(n),
    };
    let (mut pool, mut idle, mut idle_began) = (0.0, BLOCKED, 0usize);
    for t in 0..n {
        let g = &gradients[t * d..(t + 1) * d];
        if pool < idle {
            idle = pool;
            idle_began = t;
        }
        idle += model.idle_cost(g);
        for s in 0..states {
            let mut v = old_v[pad + s] + model.stay[s];
            let mut b = old_b[pad + s];
            for (m, step) in model.step.iter().enumerate() {
                let c = old_v[pad + s - 1 - m] + step[s];
                if c < v {
                    v = c;
                    b = old_b[pad + s - 1 - m];
                }
            }
            let e = pool + entry[s];
            if e < v {
                v = e;
                b = t;
            }
            new_v[pad + s] = v;
            new_b[pad + s] = b;
        }
        for &(from, to, penalty) in &model.extra {
            let c = old_v[pad + from] + penalty;
            if c < new_v[pad + to] {
                new_v[pad + to] = c;
                new_b[pad + to] = old_b[pad + from];
            }
        }
        for s in 0..states {
            new_v[pad + s] += model.cost(g, s);
        }
        let (mut best, mut ended, mut began) = (pool, Ended::Unexplained, t);
        if idle < best {
            (best, ended, began) = (idle, Ended::Idle, idle_began);
        }
        for &e in &model.exits {
            if new_v[pad + e] < best {
                best = new_v[pad + e];
                ended = Ended::Description(model.owner[e]);
                began = new_b[pad + e];
            }
        }
        pass.ended.push(ended);
        pass.began.push(began);
        pass.pool.push(best);
        pool = best;
        std::mem::swap(&mut old_v, &mut new_v);
        std::mem::swap(&mut old_b, &mut new_b);
    }
    pass
}

/// The explanation the pass found, in frame order; consecutive unexplained frames and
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
