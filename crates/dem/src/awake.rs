//! Keeping a pool's worker threads awake for the length of a run.
//!
//! A step has about a dozen parallel regions separated by short serial parts.
//! A rayon worker that finds no work spins briefly, then sleeps, and the next
//! region must wake it again. On a virtual machine whose idle vCPU has halted,
//! that wake-up can cost as much as a short region itself, so a second thread
//! makes such a region slower, not faster. MPI codes do not pay this: their
//! ranks busy-poll.
//! [`with_workers_awake`] does the same for the other workers of the pool: each
//! runs a loop that executes any pending job of the pool (`rayon::yield_now`)
//! and otherwise spins, until the run ends. The cost is CPU time burnt while the
//! run is in a serial part; results are unchanged (work is split the same way).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

/// Stops the spinning workers and waits until they have left their loop.
struct Stop {
    stop: Arc<AtomicBool>,
    running: Arc<AtomicUsize>,
}

impl Drop for Stop {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        while self.running.load(Ordering::SeqCst) > 0 {
            std::hint::spin_loop();
        }
    }
}

/// Run `f` with every other worker of the current rayon pool busy-waiting for
/// work instead of sleeping (see the module doc). Call it only on a pool that
/// the caller owns and fills with one job at a time, as [`crate::with_threads`]
/// gives: a worker of the pool that is inside another job when the spinning
/// starts would, once it picks the spinning loop up, stay in it until `f` ends.
/// Outside a pool, with one thread, or with more threads than cores, `f`
/// simply runs.
pub fn with_workers_awake<R>(f: impl FnOnce() -> R) -> R {
    let Some(me) = rayon::current_thread_index() else {
        return f();
    };
    // with more threads than cores, a spinning worker would take a core from
    // one with work, and the run gets several times slower
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    if rayon::current_num_threads() < 2 || rayon::current_num_threads() > cores {
        return f();
    }
    let guard = Stop {
        stop: Arc::new(AtomicBool::new(false)),
        running: Arc::new(AtomicUsize::new(0)),
    };
    let (stop, running) = (guard.stop.clone(), guard.running.clone());
    rayon::spawn_broadcast(move |ctx| {
        // the caller's own thread runs `f`; a late start after the end does nothing
        if ctx.index() == me {
            return;
        }
        running.fetch_add(1, Ordering::SeqCst);
        while !stop.load(Ordering::SeqCst) {
            if !matches!(rayon::yield_now(), Some(rayon::Yield::Executed)) {
                std::hint::spin_loop();
            }
        }
        running.fetch_sub(1, Ordering::SeqCst);
    });
    let out = f();
    drop(guard);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    #[test]
    fn parallel_work_gives_the_same_result_with_workers_awake_and_they_stop() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let sum = |v: &[u64]| v.par_iter().map(|x| x * x).sum::<u64>();
        let v: Vec<u64> = (0..200_000).collect();
        let plain = pool.install(|| sum(&v));
        let awake = pool.install(|| with_workers_awake(|| (0..50).map(|_| sum(&v)).max()));
        assert_eq!(awake, Some(plain));
        // the workers are free again: a broadcast reaches every one of them
        let seen = pool.broadcast(|ctx| ctx.index());
        assert_eq!(seen, vec![0, 1]);
        // outside a pool it just runs
        assert_eq!(with_workers_awake(|| 7), 7);
    }
}
