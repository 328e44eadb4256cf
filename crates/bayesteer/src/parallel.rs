//! One way to spread independent jobs (drives, cells, takeover states) over
//! worker threads: each worker takes the next index, runs it and files the
//! result under that index, so results come back in the items' order and
//! the worker count changes nothing but the time.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The worker count for a `--jobs` value: `0` means one per core.
pub fn workers(jobs: usize) -> usize {
    match jobs {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    }
}

/// Runs `f(i, &items[i])` for every item on [`workers`]`(jobs)` scoped
/// threads (never more than there are items) and returns the results in
/// the items' order. Errors are values of `R` (a `Result`), named by `f`;
/// a panic in `f` is a bug and propagates to the caller once every worker
/// has stopped.
pub fn parallel_map<T, R, F>(items: &[T], jobs: usize, f: F) -> Vec<R>
where
    T: Sync,
    R: Send,
    F: Fn(usize, &T) -> R + Sync,
{
    let next = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<R>>> = Mutex::new(items.iter().map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..workers(jobs).min(items.len()) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(item) = items.get(i) else { break };
                    let r = f(i, item);
                    slots.lock().unwrap_or_else(|p| p.into_inner())[i] = Some(r);
                }
            });
        }
    });
    // `scope` returned, so no worker panicked and every index was taken
    // by exactly one of them.
    slots
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
        .into_iter()
        .flatten()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_keep_the_items_order_for_any_worker_count() {
        let items: Vec<u64> = (0..37).collect();
        let want: Vec<u64> = items.iter().map(|x| x * x + 1).collect();
        for jobs in [1, 2, 3, 8, 100] {
            let got = parallel_map(&items, jobs, |i, x| {
                assert_eq!(i as u64, *x);
                x * x + 1
            });
            assert_eq!(got, want, "jobs = {jobs}");
        }
    }

    #[test]
    fn no_items_no_results() {
        let got: Vec<u8> = parallel_map(&[] as &[u8], 0, |_, x| *x);
        assert!(got.is_empty());
    }

    #[test]
    fn every_error_comes_back_at_its_item() {
        let got = parallel_map(&[1, -2, 3, -4], 2, |i, &x: &i32| {
            if x < 0 {
                Err(format!("item {i} is negative"))
            } else {
                Ok(x)
            }
        });
        assert_eq!(
            got,
            vec![
                Ok(1),
                Err("item 1 is negative".into()),
                Ok(3),
                Err("item 3 is negative".into())
            ]
        );
    }

    #[test]
    fn zero_jobs_means_one_worker_per_core() {
        assert!(workers(0) >= 1);
        assert_eq!(workers(3), 3);
    }
}
