//! The traceback window of a live stream: the pool's record since the last final
//! boundary, and when a piece of the explanation becomes final.
//!
//! The forward pass ([`super::viterbi`]) keeps, per state, the sample its segment began
//! at, and the pool keeps, per sample, where the piece that ended there began. So the
//! explanation a hypothesis stands for is its open segment plus the pool's traceback from
//! where that segment began: the pool boundaries form a tree (node `k` is the pool after
//! `k` samples, its parent the node its last piece began at). Every surviving hypothesis
//! (each live state, the idle run, the pool itself) hangs from one node, and everything
//! on the path from the root to their **lowest common ancestor** is what every surviving
//! path agrees on: final, whatever comes next. The window holds the records from the last
//! final node (the frontier) on; its length is the time the paths take to converge.
//!
//! After `max_lag` frames without convergence the stream commits the best path's pieces
//! that old (the pool's traceback, which is the batch decoder's answer were the stream to
//! end now) and drops every hypothesis that does not pass the committed node, so the
//! frontier stays the one node every survivor passes. A piece that ends on the newest
//! sample is never final before the run ends: frames that yield no sample after it would
//! join it at the end of a run (`super::piece_frames`).

use std::collections::{BinaryHeap, VecDeque};

use super::model::{Model, BLOCKED};
use super::viterbi::{Ended, Lattice, Piece, Sample};

/// A final (or tentative) piece and the frames it covers (run-relative gradient indices;
/// `None`: its samples all lie in a frame the piece before it took).
pub(super) type Framed = (Piece, Option<(usize, usize)>);

/// The forward pass of one run and its record since the frontier.
pub(super) struct Window {
    pub(super) lattice: Lattice,
    /// The frontier node: records start at sample `base`.
    base: usize,
    /// `F(base - 1)` (0 for `base = 0`).
    base_pool: f64,
    /// The frame of sample `base - 1` (none for `base = 0`).
    base_frame: Option<usize>,
    ended: VecDeque<Ended>,
    began: VecDeque<usize>,
    pool: VecDeque<f64>,
    /// Per sample since `base`: its gradient (`d` values), weight, position (`d` values)
    /// and frame.
    pub(super) gradients: VecDeque<f64>,
    pub(super) weights: VecDeque<f64>,
    pub(super) positions: VecDeque<f64>,
    pub(super) frame: VecDeque<usize>,
    /// Per frame from `progress_base` on, where along the samples it ends.
    pub(super) progress: VecDeque<f64>,
    pub(super) progress_base: usize,
    /// Scratch: which nodes of the window a hypothesis hangs from (all false between
    /// calls).
    marks: Vec<bool>,
    /// Scratch: the marked nodes, newest first.
    heap: BinaryHeap<usize>,
    /// Scratch of `prune`: per node of the window, its answer once known (all `None`
    /// between calls), and the nodes answered.
    known: Vec<Option<bool>>,
    touched: Vec<usize>,
    d: usize,
}

impl Window {
    /// Before the first sample, with the rest radius `radius` (unit extent).
    pub(super) fn new(model: &Model, radius: f64) -> Self {
        let everything = vec![true; model.descriptions.len()];
        Self {
            lattice: Lattice::new(model, &everything, radius),
            base: 0,
            base_pool: 0.0,
            base_frame: None,
            ended: VecDeque::new(),
            began: VecDeque::new(),
            pool: VecDeque::new(),
            gradients: VecDeque::new(),
            weights: VecDeque::new(),
            positions: VecDeque::new(),
            frame: VecDeque::new(),
            progress: VecDeque::new(),
            progress_base: 0,
            marks: Vec::new(),
            heap: BinaryHeap::new(),
            known: Vec::new(),
            touched: Vec::new(),
            d: model.n_dims,
        }
    }

    /// The first sample after the frontier.
    pub(super) fn base(&self) -> usize {
        self.base
    }

    /// Steps the pass over one sample of frame `frame`.
    pub(super) fn sample(&mut self, model: &Model, sample: Sample<'_>, frame: usize) {
        let (best, ended, began) = self.lattice.step(model, sample);
        let (g, w, at) = sample;
        self.ended.push_back(ended);
        self.began.push_back(began);
        self.pool.push_back(best);
        self.gradients.extend(g.iter().copied());
        self.weights.push_back(w);
        self.positions.extend(at.iter().copied());
        self.frame.push_back(frame);
    }

    /// The parent of node `k > base` (never before the frontier: every survivor passes
    /// it).
    fn parent(&self, k: usize) -> usize {
        let p = self.began[k - 1 - self.base];
        debug_assert!(p >= self.base, "a traceback crosses the frontier");
        p.max(self.base)
    }

    /// `F(k - 1)` for a node `k >= base`.
    fn pool_at(&self, k: usize) -> f64 {
        if k == self.base {
            self.base_pool
        } else {
            self.pool[k - 1 - self.base]
        }
    }

    /// The frame of sample `s >= base - 1`.
    fn frame_of(&self, s: usize) -> Option<usize> {
        if s + 1 == self.base {
            self.base_frame
        } else {
            self.frame.get(s - self.base).copied()
        }
    }

    /// The deepest node every surviving hypothesis passes (the frontier if none newer),
    /// after dropping the hypotheses costlier than the pool by more than `beam`.
    ///
    /// The nodes the survivors hang from are walked up the tree newest first (a heap), so
    /// the work is the nodes on their paths, not the window: a hand at rest for minutes
    /// is one idle piece, its window as long, and two survivors one step from the root.
    fn converged(&mut self, beam: f64) -> usize {
        let (base, t) = (self.base, self.lattice.t);
        if t == base {
            return base;
        }
        let worst = self.lattice.pool + beam;
        // all false between calls, so the frontier's moves need no shift
        self.marks.resize(t - base + 1, false);
        self.heap.clear();
        let (marks, heap) = (&mut self.marks, &mut self.heap);
        let mut mark = |k: usize| {
            debug_assert!(k >= base, "a survivor hangs from before the frontier");
            if let Some(m) = k.checked_sub(base).and_then(|i| marks.get_mut(i)) {
                if !*m {
                    *m = true;
                    heap.push(k);
                }
            }
        };
        mark(t);
        if self.lattice.idle > worst {
            self.lattice.idle = BLOCKED;
        }
        if self.lattice.idle < BLOCKED {
            mark(self.lattice.idle_began);
        }
        self.lattice.retain(|v, b| {
            let kept = v <= worst;
            if kept {
                mark(b);
            }
            kept
        });
        let mut agreed = base;
        while let Some(k) = self.heap.pop() {
            if k == base || self.heap.is_empty() {
                self.marks[k - base] = false;
                agreed = k;
                break;
            }
            self.marks[k - base] = false;
            let p = self.parent(k);
            if !self.marks[p - base] {
                self.marks[p - base] = true;
                self.heap.push(p);
            }
        }
        for k in self.heap.drain() {
            self.marks[k - base] = false;
        }
        agreed
    }

    /// The pieces of the pool's traceback from node `k` back to the frontier, in order,
    /// with their frames; the piece ending on sample `last_sample` extends to `last_frame`
    /// (the end of a run).
    fn chain(&self, k: usize, end: Option<(usize, usize)>) -> Vec<Framed> {
        let mut pieces = Vec::new();
        let mut node = k;
        while node > self.base {
            let first = self.parent(node);
            let last = node - 1;
            let piece = Piece {
                ended: self.ended[last - self.base],
                first,
                last,
                cost: self.pool[last - self.base] - self.pool_at(first),
            };
            let from = if first == 0 {
                Some(0)
            } else {
                self.frame_of(first - 1).map(|f| f + 1)
            };
            let to = match end {
                Some((last_sample, last_frame)) if last_sample == last => Some(last_frame),
                _ => self.frame_of(last),
            };
            let span = from.zip(to).filter(|(a, b)| a <= b);
            pieces.push((piece, span));
            node = first;
        }
        pieces.reverse();
        pieces
    }

    /// Moves the frontier to node `k` (`base <= k <= t`), dropping the records before it.
    fn advance_to(&mut self, k: usize) {
        if k == self.base {
            return;
        }
        let drop = k - self.base;
        let d = self.d;
        self.base_pool = self.pool[drop - 1];
        self.base_frame = Some(self.frame[drop - 1]);
        self.ended.drain(..drop);
        self.began.drain(..drop);
        self.pool.drain(..drop);
        self.gradients.drain(..drop * d);
        self.weights.drain(..drop);
        self.positions.drain(..drop * d);
        self.frame.drain(..drop);
        self.base = k;
        if let Some(f) = self.base_frame {
            let keep_from = (f + 1).max(self.progress_base);
            let gone = (keep_from - self.progress_base).min(self.progress.len());
            self.progress.drain(..gone);
            self.progress_base = keep_from;
        }
    }

    /// The pieces that became final: those every surviving path agrees on, and (`clock`
    /// the newest position frame) every piece that ended `lag` frames before it. For
    /// those the stream commits the best path's pieces (the pool's traceback, excluding
    /// the piece on the newest sample) that ended by then, and drops every hypothesis
    /// that does not pass the committed node or that has a boundary after it that old:
    /// so no piece ending by then can become final later. The caller must read the
    /// pieces' samples before [`Window::release`].
    pub(super) fn settle(
        &mut self,
        clock: usize,
        (lag, beam): (usize, f64),
    ) -> (Vec<Framed>, usize) {
        let t = self.lattice.t;
        let mut k = self.converged(beam);
        if k == t && k > self.base {
            k = self.parent(k); // never the piece on the newest sample
        }
        let agreed = k;
        // the newest gradient frame whose pieces must be final now
        let limit = clock.checked_sub(lag + 1);
        if let Some(limit) = limit {
            let mut node = if t > self.base { self.parent(t) } else { t };
            while node > k {
                if self.frame[node - 1 - self.base] <= limit {
                    k = node;
                    break;
                }
                node = self.parent(node);
            }
        }
        let pieces = self.chain(k, None);
        let from = self.base;
        if let Some(limit) = limit {
            let stale = k < t && self.frame[k - self.base] <= limit;
            if stale || k > agreed {
                self.prune(k, limit);
            }
        }
        (pieces, from)
    }

    /// Drops every hypothesis whose traceback misses node `k` or has a node after `k`
    /// whose last frame is at most `limit` (the pool's own is kept: it is the best path,
    /// which has none). Each survivor's traceback is walked up to `k` once, remembering
    /// each node's answer, so the work is the nodes on the survivors' paths, not the
    /// window.
    fn prune(&mut self, k: usize, limit: usize) {
        let (t, base) = (self.lattice.t, self.base);
        let (began, frame) = (&self.began, &self.frame);
        // per node j - base: unknown, or whether j's traceback passes node k and no node
        // after it ends by `limit` (all unknown between calls)
        self.known.resize(t - base + 1, None);
        let (known, touched) = (&mut self.known, &mut self.touched);
        let mut passes = |b: usize| {
            let from = touched.len();
            let mut j = b;
            let ok = loop {
                if j == k {
                    break true;
                }
                if j < k {
                    break false;
                }
                if let Some(ok) = known[j - base] {
                    break ok;
                }
                touched.push(j);
                if frame[j - 1 - base] <= limit && j != t {
                    break false;
                }
                j = began[j - 1 - base];
            };
            for &node in &touched[from..] {
                known[node - base] = Some(ok);
            }
            ok
        };
        let lattice = &mut self.lattice;
        lattice.retain(|_, b| passes(b));
        if !passes(lattice.idle_began) {
            lattice.idle = BLOCKED;
        }
        for node in self.touched.drain(..) {
            self.known[node - base] = None;
        }
    }

    /// Commits the rest of the run (`n_frames` gradients): the pool's traceback from the
    /// newest sample, its last piece extended to the last frame.
    pub(super) fn finish(&mut self, n_frames: usize) -> (Vec<Framed>, usize) {
        let t = self.lattice.t;
        let end = (t > 0).then(|| (t - 1, n_frames.saturating_sub(1)));
        (self.chain(t, end), self.base)
    }

    /// The best guess so far beyond the frontier (the last piece to frame `newest`).
    pub(super) fn partial(&self, newest: usize) -> Vec<Framed> {
        let t = self.lattice.t;
        let end = (t > 0).then(|| (t - 1, newest));
        self.chain(t, end)
    }

    /// After reading the pieces `settle` returned: drop their records.
    pub(super) fn release(&mut self, pieces: &[Framed]) {
        if let Some((last, _)) = pieces.last() {
            self.advance_to(last.last + 1);
        }
    }
}
