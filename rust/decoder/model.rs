//! The decoder's states: every description a chain of states per tempo, a loop a cyclic
//! chain.
//!
//! The stream is read in equal steps of path length (`prepare::sample`), so a state is a
//! piece of the shape, not of a performance's timing. A description's path (its unravelled
//! gradients) is smoothed as the stream is and resampled along its arc length once per
//! **tempo** `tau` of `config.tempos()`, to `n = max(2, round(l / tau))` positions: copy
//! `tau` matches a performance that covers `tau` of the description's steps per sampling
//! step, so the copies span the sizes a performance may have against the description, and
//! inside one copy the local warp (stays and skips) absorbs the rest. The copies of one
//! description compete as descriptions of their own and report as it.
//!
//! A description whose smoothed path winds a full turn about its centroid is **cyclic**: its
//! path is cut at the first point where the winding reaches one turn, and that lap is the
//! cyclic chain `C_0 .. C_{n-1}`, `C_{n-1}` leading back to `C_0`. It may be entered at any
//! phase but may end only after most of a lap: `K = config.phases()` first-lap chains
//! `F^k` (chain `k` starts at phase `o_k = round(k n / K)` and runs a whole lap, then
//! continues into `C`), each entered only in its first `o_{k+1} - o_k` states, and only `C`
//! may be left. So a loop runs at least `1 - 1/K` of a turn before it ends and then any
//! number of turns; a straight stroke cannot be a loop, since a lap has to turn through
//! every direction. A linear chain is entered at its first state and left from its last.
//!
//! Transitions inside a chain: stay (cost `warp_cost`), advance one position (free), or
//! skip `m <= max_skip` positions (cost `m warp_cost`). A position is held for at most
//! `1 + max_stays` samples (it is that many states, one per sample stayed), so a copy is
//! performed at no less than `1 / (1 + max_stays)` of its positions per sample: a loop
//! cannot explain a straight stretch by waiting on the state that points along it, nor a
//! stroke back and forth by waiting while the hand comes back. Entering a description
//! costs `segment_cost`.

use ndarray::ArrayView2;

use super::config::DecoderConfig;
use super::shape::{resample, smooth, unit_steps, unravel, winding};
use crate::encoding::check_finite;
use crate::error::{Error, Result};
use crate::memory;
use crate::response::InstructionSet;

/// A transition that is not allowed.
pub(crate) const BLOCKED: f64 = f64::INFINITY;

/// One description at one tempo as the decoder models it.
#[derive(Debug, Clone, PartialEq)]
pub struct DescriptionModel {
    /// The description (its index in the set given).
    pub description: usize,
    /// The tempo: description steps per sampling step.
    pub tempo: f64,
    /// Its first state.
    pub first_state: usize,
    /// Its number of states (all chains).
    pub n_states: usize,
    /// States of one lap (cyclic) or of the chain (linear).
    pub lap_states: usize,
    /// Whether it is cyclic.
    pub cyclic: bool,
    /// Its confidence group: segments are compared with explanations that use no
    /// description of the same group.
    pub group: usize,
    /// The resampled path, `(lap_states + 1) x d` row-major (a lap, for a cyclic one).
    pub path: Vec<f64>,
}

/// The model's states and transitions written out ([`Model::graph`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Graph {
    /// State gradients, `(S, d)`.
    pub gradients: ndarray::Array2<f64>,
    /// Per state `||p||^2`.
    pub energy: ndarray::Array1<f64>,
    /// Per state the chance credit `kappa (1 + ||p||^2)`.
    pub chance: ndarray::Array1<f64>,
    /// Per state, the cost of entering it from the pool (infinite: not an entry).
    pub entry: ndarray::Array1<f64>,
    /// States a segment may end in.
    pub exits: Vec<usize>,
    /// Description copy (index into [`Model::descriptions`]) of each state.
    pub owner: Vec<usize>,
    /// Phase of each state.
    pub phase: Vec<usize>,
    /// The transitions `(from, to, penalty)` inside a chain, stays included.
    pub edges: Vec<(usize, usize, f64)>,
    /// The transitions across chains (lap ends, wraps), tried after entries.
    pub extra: Vec<(usize, usize, f64)>,
}

/// The states and transitions of every description.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub(crate) n_dims: usize,
    pub(crate) n_states: usize,
    /// Gradients, component-major: `grad[c * n_states + s]`.
    pub(crate) grad: Vec<f64>,
    /// `||p||^2` per state.
    pub(crate) energy: Vec<f64>,
    /// The chance credit `kappa (1 + ||p||^2)` per state: a frame `g` of weight `w` costs
    /// `||g - p||^2 - w chance`.
    pub(crate) chance: Vec<f64>,
    /// Penalty of a self-loop on `s` (blocked: a stay moves to the next sub-state).
    pub(crate) stay: Vec<f64>,
    /// Penalty of `s - 1 - k -> s`: `step[k][s]`.
    pub(crate) step: Vec<Vec<f64>>,
    /// States per chain position (`1 + max_stays`): state `s` is position `s / depth`, held
    /// `s % depth` frames.
    pub(crate) depth: usize,
    /// Penalty of advancing from position `p - 1 - m` (any state) to position `p`:
    /// `advance[m][p]`, the same transitions as `step` read per position.
    pub(crate) advance: Vec<Vec<f64>>,
    /// Penalty of entering `s` from the pool.
    pub(crate) entry: Vec<f64>,
    /// Transitions across chains (lap ends and wraps): `(from, to, penalty)`.
    pub(crate) extra: Vec<(usize, usize, f64)>,
    /// States a segment may end in, ascending.
    pub(crate) exits: Vec<usize>,
    /// Description copy (index into `descriptions`) of each state.
    pub(crate) owner: Vec<usize>,
    /// Phase of each state in its description's lap (or its chain position).
    pub(crate) phase: Vec<usize>,
    /// Per description.
    pub(crate) descriptions: Vec<DescriptionModel>,
    pub(crate) warp_cost: f64,
    pub(crate) kappa: f64,
    /// The stream's smoothing width (frames), as the descriptions were smoothed.
    pub(crate) smoothing: f64,
    /// The noise floor, in smoothed noise steps.
    pub(crate) floor_sigmas: f64,
    /// The sampling step, a fraction of the stream's extent.
    pub(crate) sample_step: f64,
    /// The instruction set the forward pass's full step runs on (every one gives the same
    /// bits).
    pub(crate) instruction_set: InstructionSet,
    /// The rest radius, a fraction of the stream's extent.
    pub(crate) rest_radius: f64,
}

/// A lap and whether the path is cyclic. A path that winds a full turn about its centroid
/// is cut where it comes back closest to its start, among the points that have wound
/// between three quarters of a turn and one and a quarter; otherwise the whole path.
fn lap_of(path: &[f64], d: usize) -> (Vec<f64>, bool) {
    let w = winding(path, d);
    let turn = std::f64::consts::TAU;
    if !w.iter().any(|a| a.abs() >= turn) {
        return (path.to_vec(), false);
    }
    let gap = |i: usize| -> f64 {
        (0..d)
            .map(|c| (path[i * d + c] - path[c]).powi(2))
            .sum::<f64>()
    };
    let end = (2..w.len())
        .filter(|&i| (0.75 * turn..=1.25 * turn).contains(&w[i].abs()))
        .min_by(|&a, &b| gap(a).total_cmp(&gap(b)));
    match end {
        Some(end) => (path[..=end * d].to_vec(), true),
        None => (path.to_vec(), false),
    }
}

/// Shears a lap's resampled points so that its last point is its first (the closure error
/// spread evenly along it), so that a loop laid round after round does not drift.
fn close(points: &mut [f64], d: usize) {
    let n = points.len() / d - 1;
    for c in 0..d {
        let error = points[n * d + c] - points[c];
        for k in 0..=n {
            points[k * d + c] -= error * k as f64 / n as f64;
        }
    }
}

/// The states a model may hold. Each costs about 150 bytes at the default configuration, so
/// a model stays under about 150 MB; the default set at the default configuration has
/// 21,802. [`Model::new`] counts the states first and refuses a set past it.
pub const MAX_STATES: usize = 1_000_000;

/// One description's smoothed lap (its whole path when it is not cyclic).
struct Lap {
    points: Vec<f64>,
    cyclic: bool,
}

impl Lap {
    fn of(description: ArrayView2<'_, f64>, config: &DecoderConfig) -> Self {
        let d = description.ncols();
        let gradients: Vec<f64> = description.iter().copied().collect();
        let path = smooth(&unravel(&gradients, d), d, config.smoothing_frames());
        let (points, cyclic) = lap_of(&path, d);
        Self { points, cyclic }
    }

    /// The positions of its copy at `tempo` (a loop has more than one frame may skip).
    fn positions(&self, d: usize, tempo: f64, max_skip: usize) -> usize {
        let steps = self.points.len() / d - 1;
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // <= 4 l
        let n = ((steps as f64 / tempo).round() as usize).max(2);
        if self.cyclic {
            n.max(max_skip + 2)
        } else {
            n
        }
    }

    /// The states and the chain-to-cycle links its copies at every tempo add (saturating).
    fn size(&self, d: usize, config: &DecoderConfig) -> (usize, usize) {
        let depth = config.max_stays() + 1;
        let links_per_chain = depth * (1..=config.max_skip() + 1).sum::<usize>();
        let (mut states, mut links) = (0_usize, 0_usize);
        for tempo in config.tempos() {
            let n = self.positions(d, tempo, config.max_skip());
            let chains = if self.cyclic {
                config.phases().min(n) + 1
            } else {
                1
            };
            states = states.saturating_add(depth.saturating_mul(n).saturating_mul(chains));
            if self.cyclic {
                links = links.saturating_add(links_per_chain.saturating_mul(chains));
            }
        }
        (states, links)
    }
}

/// Each description's lap, checked, and the states and links the model will hold.
fn plan(
    descriptions: &[ArrayView2<'_, f64>],
    d: usize,
    config: &DecoderConfig,
) -> Result<(Vec<Lap>, usize, usize)> {
    let mut laps = memory::with_capacity("decoder model states", &[descriptions.len()])?;
    let (mut planned, mut links) = (0_usize, 0_usize);
    for description in descriptions {
        check_description(*description, d)?;
        let lap = Lap::of(*description, config);
        let (states, more) = lap.size(d, config);
        planned = planned.saturating_add(states);
        links = links.saturating_add(more);
        if planned > MAX_STATES {
            return Err(Error::InvalidParameter {
                name: "primitives",
                expected: "descriptions that make at most 1000000 decoder states \
                           (MAX_STATES; fewer descriptions, shorter ones or a narrower \
                           tempo_range)",
                #[allow(clippy::cast_precision_loss)] // a count, shown
                got: planned as f64,
            });
        }
        laps.push(lap);
    }
    Ok((laps, planned, links))
}

struct Builder {
    d: usize,
    max_skip: usize,
    /// States per chain position: a position is held for at most this many frames.
    depth: usize,
    warp: f64,
    /// Row-major `(states, d)`.
    grads: Vec<f64>,
    stay: Vec<f64>,
    step: Vec<Vec<f64>>,
    entry: Vec<f64>,
    extra: Vec<(usize, usize, f64)>,
    exits: Vec<usize>,
    owner: Vec<usize>,
    phase: Vec<usize>,
}

impl Builder {
    fn len(&self) -> usize {
        self.owner.len()
    }

    /// A chain of positions with the given gradients (row-major, per phase), linked inside;
    /// position `j` is `depth` states `(j, r)`, `r` the frames it has stayed.
    fn chain(&mut self, gradients: &[f64], phases: &[usize], owner: usize) -> usize {
        let first = self.len();
        let depth = self.depth;
        for (j, &phase) in phases.iter().enumerate() {
            for r in 0..depth {
                self.grads
                    .extend_from_slice(&gradients[phase * self.d..(phase + 1) * self.d]);
                // the state `k + 1` before this one, for k in 0 .. step.len()
                for (k, step) in self.step.iter_mut().enumerate() {
                    let back = k + 1;
                    let penalty = if r > 0 {
                        // (j, r - 1) -> (j, r): a stay
                        if back == 1 {
                            self.warp
                        } else {
                            BLOCKED
                        }
                    } else if back <= j * depth {
                        // (j - 1 - m, any r) -> (j, 0): an advance over m skipped positions
                        let m = j - 1 - (j * depth - back) / depth;
                        if m <= self.max_skip {
                            m as f64 * self.warp
                        } else {
                            BLOCKED
                        }
                    } else {
                        BLOCKED
                    };
                    step.push(penalty);
                }
                self.stay.push(BLOCKED);
                self.entry.push(BLOCKED);
                self.owner.push(owner);
                self.phase.push(phase);
            }
        }
        first
    }

    /// A cyclic description of `n` positions: `phases` first-lap chains, each entered in its
    /// first positions, continuing into the cyclic chain, which alone may be left.
    fn cyclic(&mut self, steps: &[f64], n: usize, phases: usize, owner: usize, cost: f64) {
        let depth = self.depth;
        let offsets: Vec<usize> = (0..=phases).map(|k| k * n / phases).collect();
        let heads: Vec<usize> = offsets[..phases]
            .iter()
            .map(|&o| {
                let order: Vec<usize> = (0..n).map(|j| (o + j) % n).collect();
                self.chain(steps, &order, owner)
            })
            .collect();
        let order: Vec<usize> = (0..n).collect();
        let cycle = self.chain(steps, &order, owner);
        for (k, &head) in heads.iter().enumerate() {
            for j in 0..offsets[k + 1] - offsets[k] {
                self.entry[head + j * depth] = cost;
            }
            self.continue_into(head, n, cycle, n, offsets[k]);
        }
        self.continue_into(cycle, n, cycle, n, 0);
        self.exits.extend(cycle..cycle + n * depth);
    }

    /// A linear description of `n` positions: entered at the first, left from the last.
    fn linear(&mut self, steps: &[f64], n: usize, owner: usize, cost: f64) {
        let depth = self.depth;
        let order: Vec<usize> = (0..n).collect();
        let head = self.chain(steps, &order, owner);
        self.entry[head] = cost;
        self.exits.extend(head + (n - 1) * depth..head + n * depth);
    }

    /// Links the end of a chain of `len` positions at `from_first` on into the cyclic chain
    /// at `cycle` (`n` positions), whose position `(start + j) % n` follows chain position
    /// `j` (`j >= len` beyond its end).
    fn continue_into(
        &mut self,
        from_first: usize,
        len: usize,
        cycle: usize,
        n: usize,
        start: usize,
    ) {
        let depth = self.depth;
        for m in 0..=self.max_skip {
            for j in len.saturating_sub(1 + m)..len {
                let target = j + 1 + m; // chain position reached, >= len
                let to = cycle + ((start + target) % n) * depth;
                for r in 0..depth {
                    self.extra
                        .push((from_first + j * depth + r, to, m as f64 * self.warp));
                }
            }
        }
    }
}

/// Checks one description: `(l >= 1, d)` with `d` the set's, finite.
fn check_description(description: ArrayView2<'_, f64>, d: usize) -> Result<()> {
    let (l, di) = description.dim();
    if !(2..=3).contains(&di) || di != d {
        return Err(Error::shape(
            "primitives",
            format!("descriptions of shape (l, {d}) with d 2 or 3"),
            &[l, di],
        ));
    }
    if l == 0 {
        return Err(Error::Empty {
            name: "primitives",
            expected: "descriptions of at least one gradient",
        });
    }
    check_finite("primitives", description)
}

impl Builder {
    /// The states of one (checked) description `i`, one copy per tempo; `copy` is the
    /// index of the first copy (the owner of its states).
    fn description(
        &mut self,
        lap: &Lap,
        (i, copy): (usize, usize),
        group: usize,
        config: &DecoderConfig,
    ) -> Vec<DescriptionModel> {
        config
            .tempos()
            .into_iter()
            .enumerate()
            .map(|(k, tempo)| {
                let n = lap.positions(self.d, tempo, self.max_skip);
                let mut m = self.copy(&lap.points, n, lap.cyclic, copy + k, config);
                m.description = i;
                m.tempo = tempo;
                m.group = group;
                m
            })
            .collect()
    }

    /// The states of one lap or chain resampled to `n` positions, owned by `owner`.
    fn copy(
        &mut self,
        lap: &[f64],
        n: usize,
        cyclic: bool,
        owner: usize,
        config: &DecoderConfig,
    ) -> DescriptionModel {
        let d = self.d;
        let mut points = resample(lap, d, n);
        if cyclic {
            close(&mut points, d);
        }
        let steps = unit_steps(&points, d);
        let first_state = self.len();
        if cyclic {
            self.cyclic(
                &steps,
                n,
                config.phases().min(n),
                owner,
                config.segment_cost(),
            );
        } else {
            self.linear(&steps, n, owner, config.segment_cost());
        }
        DescriptionModel {
            description: owner,
            tempo: 1.0,
            first_state,
            n_states: self.len() - first_state,
            lap_states: n,
            cyclic,
            group: 0,
            path: points,
        }
    }
}

impl Model {
    /// Builds the states of `descriptions` (each `(l_i, d)` unit or zero gradients), with
    /// `groups[i]` the confidence group of description `i`.
    ///
    /// # Errors
    /// [`Error::Empty`] for no descriptions or an empty one, [`Error::Shape`] for `d` not
    /// 2 or 3 or differing, or `groups` of the wrong length, [`Error::NonFinite`] for NaN.
    pub fn new(
        descriptions: &[ArrayView2<'_, f64>],
        groups: &[usize],
        config: &DecoderConfig,
    ) -> Result<Self> {
        let Some(first) = descriptions.first() else {
            return Err(Error::Empty {
                name: "primitives",
                expected: "at least one description",
            });
        };
        let d = first.ncols();
        if groups.len() != descriptions.len() {
            return Err(Error::shape(
                "groups",
                format!("one group per description ({})", descriptions.len()),
                &[groups.len()],
            ));
        }
        let max_skip = config.max_skip();
        let depth = config.max_stays() + 1;
        // the size first: a set past MAX_STATES is refused before anything is built, and
        // every table is reserved (fallibly) at its final size
        let what = "decoder model states";
        let (laps, planned, links) = plan(descriptions, d, config)?;
        let mut step = memory::with_capacity(what, &[depth * (max_skip + 1)])?;
        for _ in 0..depth * (max_skip + 1) {
            step.push(memory::with_capacity(what, &[planned])?);
        }
        let mut b = Builder {
            d,
            max_skip,
            depth,
            warp: config.warp_cost(),
            grads: memory::with_capacity(what, &[planned, d])?,
            stay: memory::with_capacity(what, &[planned])?,
            step,
            entry: memory::with_capacity(what, &[planned])?,
            extra: memory::with_capacity(what, &[links])?,
            exits: memory::with_capacity(what, &[planned])?,
            owner: memory::with_capacity(what, &[planned])?,
            phase: memory::with_capacity(what, &[planned])?,
        };
        let mut models = memory::with_capacity(what, &[descriptions.len(), config.tempos().len()])?;
        for (i, lap) in laps.iter().enumerate() {
            let copies = b.description(lap, (i, models.len()), groups[i], config);
            models.extend(copies);
        }
        let n_states = b.len();
        debug_assert!(n_states == planned && b.extra.len() <= links);
        let kappa = config.kappa();
        let what = "decoder model states";
        let mut grad = memory::filled(what, &[d, n_states], 0.0)?;
        let mut energy = memory::filled(what, &[n_states], 0.0)?;
        let mut chance = memory::filled(what, &[n_states], 0.0)?;
        for (s, g) in b.grads.chunks_exact(d).enumerate() {
            energy[s] = g.iter().map(|v| v * v).sum();
            chance[s] = kappa * (1.0 + energy[s]);
            for c in 0..d {
                grad[c * n_states + s] = g[c];
            }
        }
        Ok(Self {
            n_dims: d,
            n_states,
            grad,
            energy,
            chance,
            stay: b.stay,
            advance: (0..=max_skip)
                .map(|m| {
                    let column = &b.step[(1 + m) * depth - 1];
                    column.iter().step_by(depth).copied().collect()
                })
                .collect(),
            depth,
            step: b.step,
            entry: b.entry,
            extra: b.extra,
            exits: b.exits,
            owner: b.owner,
            phase: b.phase,
            descriptions: models,
            warp_cost: config.warp_cost(),
            kappa,
            smoothing: config.smoothing_frames(),
            floor_sigmas: config.floor_sigmas(),
            sample_step: config.sample_step(),
            instruction_set: InstructionSet::Best,
            rest_radius: config.rest_radius(),
        })
    }

    /// The sampling step and the rest radius, fractions of the stream's extent.
    pub(crate) fn steps(&self) -> (f64, f64) {
        (self.sample_step, self.rest_radius)
    }

    /// The same model with the forward pass's full step forced onto one instruction set
    /// (for benchmarks and tests); `None` when this CPU does not run it. Every instruction
    /// set gives the same decoding, bit for bit.
    #[must_use]
    pub fn with_instruction_set(self, instruction_set: InstructionSet) -> Option<Self> {
        instruction_set.is_available().then_some(Self {
            instruction_set,
            ..self
        })
    }

    /// The instruction set the forward pass's full step runs on.
    #[must_use]
    pub fn instruction_set(&self) -> InstructionSet {
        self.instruction_set
    }

    /// The modelled descriptions, each at every tempo (its copies consecutive), in the
    /// order given.
    #[must_use]
    pub fn descriptions(&self) -> &[DescriptionModel] {
        &self.descriptions
    }

    /// The number of states.
    #[must_use]
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// The state graph written out, every transition an edge (for oracle tests).
    #[must_use]
    pub fn graph(&self) -> Graph {
        let (s_n, d) = (self.n_states, self.n_dims);
        let gradients = ndarray::Array2::from_shape_fn((s_n, d), |(s, c)| self.grad[c * s_n + s]);
        let mut edges: Vec<(usize, usize, f64)> = (0..s_n)
            .filter(|&s| self.stay[s].is_finite())
            .map(|s| (s, s, self.stay[s]))
            .collect();
        for (m, step) in self.step.iter().enumerate() {
            for (s, &penalty) in step.iter().enumerate() {
                if penalty.is_finite() {
                    edges.push((s - 1 - m, s, penalty));
                }
            }
        }
        Graph {
            gradients,
            energy: ndarray::Array1::from(self.energy.clone()),
            chance: ndarray::Array1::from(self.chance.clone()),
            entry: ndarray::Array1::from(self.entry.clone()),
            exits: self.exits.clone(),
            owner: self.owner.clone(),
            phase: self.phase.clone(),
            edges,
            extra: self.extra.clone(),
        }
    }

    /// The cost of frame gradient `g` of weight `w` on state `s`: its squared distance less
    /// `w` times the state's chance credit.
    #[inline]
    pub(crate) fn cost(&self, g: &[f64], w: f64, s: usize) -> f64 {
        let mut energy = 0.0;
        let mut cross = 0.0;
        for (c, gc) in g.iter().enumerate() {
            energy += gc * gc;
            cross += gc * self.grad[c * self.n_states + s];
        }
        energy + self.energy[s] - 2.0 * cross - w * self.chance[s]
    }

    /// The cost of sample gradient `g` at position `at` on the idle state (a still hand:
    /// zero gradient) anchored at `anchor`, with rest radius `radius` and `path` drawn
    /// since the anchor: within the radius, a sample costs as a still one once the path is
    /// at least the radius (the hand winds about where it stood), and no more than
    /// unexplained before (`viterbi` states the model).
    #[inline]
    pub(crate) fn idle_cost(
        &self,
        g: &[f64],
        (at, anchor): (&[f64], &[f64]),
        (radius, path): (f64, f64),
    ) -> f64 {
        let moved = g.iter().map(|v| v * v).sum::<f64>() - self.kappa;
        let away: f64 = at.iter().zip(anchor).map(|(a, b)| (a - b) * (a - b)).sum();
        if away >= radius * radius {
            moved
        } else if path >= radius {
            -self.kappa
        } else {
            moved.min(0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;

    fn loop_gradients(n: usize, turns: f64) -> Array2<f64> {
        Array2::from_shape_fn((n, 2), |(j, c)| {
            let a = turns * std::f64::consts::TAU * (j as f64 + 0.5) / n as f64;
            if c == 0 {
                -a.sin()
            } else {
                a.cos()
            }
        })
    }

    #[test]
    fn a_loop_is_cyclic_with_phase_chains_and_a_stroke_is_linear() {
        let config =
            DecoderConfig::new(0.3, 3.0, 0.1, 3, 1, 0.02, (1.0, 2.0), 0.75, 1.5, 3.0, 0.1).unwrap();
        let line = Array2::from_shape_fn((20, 2), |(_, c)| if c == 0 { 1.0 } else { 0.0 });
        let circle = loop_gradients(60, 1.3);
        let model = Model::new(&[line.view(), circle.view()], &[0, 1], &config).unwrap();
        // tempos 1, sqrt 2, 2: three copies of each, the copies of one description together
        let [l1, _, l2, c1, _, c2] = model.descriptions() else {
            panic!("three copies of two descriptions")
        };
        assert_eq!((l1.description, l2.description, c1.description), (0, 0, 1));
        assert!((l2.tempo - 2.0).abs() < 1e-9 && (c1.tempo - 1.0).abs() < 1e-9);
        assert!(!l1.cyclic && c1.cyclic);
        assert_eq!((l1.lap_states, l2.lap_states), (20, 10));
        let depth = config.max_stays() + 1;
        assert_eq!(l2.n_states, 10 * depth);
        // one lap of 60 / 1.3 gradients, then half as many states at tempo 2
        assert!((44..=48).contains(&c1.lap_states), "{}", c1.lap_states);
        assert!((22..=24).contains(&c2.lap_states), "{}", c2.lap_states);
        let c = c2;
        assert_eq!(c.n_states, (config.phases() + 1) * c.lap_states * depth);
        // every phase of the lap can be entered exactly once
        let entries: Vec<usize> = (c.first_state..c.first_state + c.n_states)
            .filter(|&s| model.entry[s].is_finite())
            .map(|s| model.phase[s])
            .collect();
        let mut sorted = entries.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..c.lap_states).collect::<Vec<_>>());
        // only the cyclic chain can be left (and a linear chain's last position)
        let exits = model
            .exits
            .iter()
            .filter(|&&e| (c.first_state..c.first_state + c.n_states).contains(&e))
            .count();
        assert_eq!(exits, depth * c.lap_states);
    }

    #[test]
    fn the_size_is_counted_before_the_model_is_built() {
        let config = DecoderConfig::default();
        let line = Array2::from_shape_fn((20, 2), |(_, c)| if c == 0 { 1.0 } else { 0.0 });
        let circle = loop_gradients(60, 1.3);
        let small = loop_gradients(9, 1.0);
        let views = [line.view(), circle.view(), small.view()];
        let model = Model::new(&views, &[0, 1, 2], &config).unwrap();
        let (mut states, mut links) = (0, 0);
        for v in &views {
            let (s, l) = Lap::of(*v, &config).size(2, &config);
            states += s;
            links += l;
        }
        assert_eq!(model.n_states, states);
        assert_eq!(model.grad.len(), 2 * states);
        assert!(model.extra.len() <= links && !model.extra.is_empty());
        // past the limit: refused by its count, before a state is built
        let many = vec![line.view(); MAX_STATES / 100];
        let groups: Vec<usize> = (0..many.len()).collect();
        let e = Model::new(&many, &groups, &config).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("primitives: expected descriptions that make at most"),
            "{e}"
        );
    }
}
