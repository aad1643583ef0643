//! Running independent pieces of work (blocks of window starts, chunks of frames) on a
//! chosen number of threads.
//!
//! `threads = 1` runs inline (no pool, no synchronisation: the cheapest call for short
//! streams); `0` uses rayon's global pool (every core); any other count uses a pool of that
//! size, built once and cached for later calls.

use std::sync::{Arc, Mutex, OnceLock, PoisonError};

use rayon::prelude::*;
use rayon::ThreadPool;

/// Calls `work` on every item, on `threads` threads.
pub(crate) fn for_each<T, F>(threads: usize, items: Vec<T>, work: F)
where
    T: Send,
    F: Fn(T) + Sync + Send,
{
    if threads == 1 || items.len() <= 1 {
        items.into_iter().for_each(work);
        return;
    }
    let parallel = || items.into_par_iter().for_each(&work);
    match pool(threads) {
        Some(pool) => pool.install(parallel),
        None => parallel(),
    }
}

/// `work` on every item, on `threads` threads; the results in item order.
pub(crate) fn map<T, R, F>(threads: usize, items: Vec<T>, work: F) -> Vec<R>
where
    T: Send,
    R: Send,
    F: Fn(T) -> R + Sync + Send,
{
    if threads == 1 || items.len() <= 1 {
        return items.into_iter().map(work).collect();
    }
    let parallel = || items.into_par_iter().map(&work).collect();
    match pool(threads) {
        Some(pool) => pool.install(parallel),
        None => parallel(),
    }
}

/// The cached pool of `threads` threads; `None` means "use the global pool" (for 0, or if a
/// pool cannot be built, which only costs parallelism, never correctness).
type Pools = Mutex<Vec<(usize, Arc<ThreadPool>)>>;

fn pool(threads: usize) -> Option<Arc<ThreadPool>> {
    static POOLS: OnceLock<Pools> = OnceLock::new();
    if threads == 0 {
        return None;
    }
    let mut pools = POOLS
        .get_or_init(|| Mutex::new(Vec::new()))
        .lock()
        .unwrap_or_else(PoisonError::into_inner);
    if let Some((_, pool)) = pools.iter().find(|(n, _)| *n == threads) {
        return Some(Arc::clone(pool));
    }
    let pool = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .ok()?,
    );
    pools.push((threads, Arc::clone(&pool)));
    Some(pool)
}
