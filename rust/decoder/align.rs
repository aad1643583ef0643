//! Inside one decoded segment, over its samples (`mod.rs` maps them to frames): which state
//! each sample took (the alignment), the turns it ran, the description's path laid along
//! it, and the segment's confidence.
//!
//! The forward pass keeps only where each segment began; the alignment is the same
//! recurrence again over the segment's samples and its description's states alone, entered
//! at the first sample and left at the last, with back-pointers (`O(samples x states)` for
//! that one description). Its cost equals the segment's cost in the forward pass, since
//! the pass's path is the cheapest with that beginning.
//!
//! **Confidence** is `(alt - cost) / (-cost)`, in [0, 1]: `cost` is the segment's cost and
//! `alt` the cheapest explanation of the same samples that uses no description of the
//! segment's group (the forward pass again over those samples, from and to the pool). `alt`
//! is at most 0 (nothing explained) and at least `cost` (else the decoder would have chosen
//! it), so 1 means nothing else explains these samples at all, and 0 that another group
//! explains them as well.

use super::model::{Model, BLOCKED};
use super::viterbi::{forward, Read};
use crate::error::Result;
use crate::interrupt::Stop;
use crate::memory;

/// The alignment of one segment.
pub(crate) struct Alignment {
    /// The phase (state of the description's lap or chain) of each sample.
    pub(crate) phases: Vec<usize>,
    /// States advanced over the segment plus the first, over the lap's states.
    pub(crate) turns: f64,
    /// The description's resampled path at the segment's first sample and after each sample,
    /// `(samples + 1) x d` row-major.
    pub(crate) positions: Vec<f64>,
}

/// No back-pointer: the state was entered from the pool.
const ENTERED: u32 = u32::MAX;

/// The cheapest path of description `index` over `gradients` (the segment's samples,
/// `n x d` row-major), entered at the first sample and ending on an exit state.
///
/// Fails when the `samples x states` back-pointers do not fit in memory.
pub(crate) fn align(
    model: &Model,
    index: usize,
    gradients: &[f64],
    weights: &[f64],
) -> Result<Alignment> {
    let d = model.n_dims;
    let n = gradients.len() / d;
    let desc = &model.descriptions[index];
    let (first, width) = (desc.first_state, desc.n_states);
    let pad = model.step.len();
    let extra: Vec<(usize, usize, f64)> = model
        .extra
        .iter()
        .filter(|(from, _, _)| model.owner[*from] == index)
        .map(|&(from, to, p)| (from - first, to - first, p))
        .collect();
    let mut old = vec![BLOCKED; pad + width];
    let mut new = old.clone();
    let what = "decoder alignment back-pointers (frames x states)";
    let mut back = memory::filled(what, &[n, width], ENTERED)?;
    for t in 0..n {
        let g = &gradients[t * d..(t + 1) * d];
        let row = &mut back[t * width..(t + 1) * width];
        for s in 0..width {
            let global = first + s;
            let (mut v, mut from) = if t == 0 {
                (model.entry[global], ENTERED)
            } else {
                (old[pad + s] + model.stay[global], index_u32(s))
            };
            if t > 0 {
                for (m, step) in model.step.iter().enumerate() {
                    let c = old[pad + s - 1 - m] + step[global];
                    if c < v {
                        v = c;
                        from = index_u32(s - 1 - m);
                    }
                }
            }
            new[pad + s] = v;
            row[s] = from;
        }
        if t > 0 {
            for &(from, to, penalty) in &extra {
                let c = old[pad + from] + penalty;
                if c < new[pad + to] {
                    new[pad + to] = c;
                    row[to] = index_u32(from);
                }
            }
        }
        for s in 0..width {
            new[pad + s] += model.cost(g, weights[t], first + s);
        }
        std::mem::swap(&mut old, &mut new);
    }
    let mut state = model
        .exits
        .iter()
        .filter(|&&e| model.owner[e] == index)
        .map(|&e| e - first)
        .fold(None, |best: Option<usize>, s| match best {
            Some(b) if old[pad + b] <= old[pad + s] => Some(b),
            _ => Some(s),
        })
        .unwrap_or(width - 1);
    let mut states = vec![0usize; n];
    for t in (0..n).rev() {
        states[t] = state;
        let from = back[t * width + state];
        if from != ENTERED {
            state = from as usize;
        }
    }
    let lap = desc.lap_states;
    let phases: Vec<usize> = states.iter().map(|&s| model.phase[first + s]).collect();
    let mut advanced = 1usize;
    for pair in phases.windows(2) {
        advanced += (pair[1] + lap - pair[0]) % lap;
    }
    let point = |k: usize, c: usize| desc.path[k * d + c];
    let mut positions = Vec::with_capacity((n + 1) * d);
    positions.extend((0..d).map(|c| point(phases[0], c)));
    // the samples that hold one position share its step evenly, so a slow stretch is laid
    // as a slow stretch, not as a stop and a jump
    let mut t = 0;
    while t < n {
        let phase = phases[t];
        let held = phases[t..].iter().take_while(|&&p| p == phase).count();
        for i in 1..=held {
            let u = i as f64 / held as f64;
            positions.extend(
                (0..d).map(|c| point(phase, c) + u * (point(phase + 1, c) - point(phase, c))),
            );
        }
        t += held;
    }
    Ok(Alignment {
        phases,
        turns: advanced as f64 / lap as f64,
        positions,
    })
}

fn index_u32(s: usize) -> u32 {
    // a description's states are far fewer than 2^32 (checked by the model's size limit)
    u32::try_from(s).unwrap_or(ENTERED - 1)
}

/// The confidence of a segment of description `index` with cost `cost` over `read` (its
/// samples); fails as [`forward`] does.
pub(crate) fn confidence(
    model: &Model,
    index: usize,
    read: Read<'_>,
    cost: f64,
    stop: &Stop,
) -> Result<f64> {
    if cost >= 0.0 {
        return Ok(0.0);
    }
    let group = model.descriptions[index].group;
    let allowed: Vec<bool> = model
        .descriptions
        .iter()
        .map(|other| other.group != group)
        .collect();
    let pass = forward(model, read, &allowed, stop)?;
    let alt = pass.pool.last().copied().unwrap_or(0.0);
    Ok(((alt - cost) / -cost).clamp(0.0, 1.0))
}
