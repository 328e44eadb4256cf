//! [`WorkerPool`]: worker threads kept for the life of a batch, that run one
//! job at a time over chunks of work they share.
//!
//! A job is broadcast to every worker over its channel; the workers and the
//! calling thread then take chunk indices from the job's counter until none
//! are left (so a thread the OS pauses does not hold the others up), and the
//! caller returns once every chunk is done, without waiting for a late
//! worker to wake. Each chunk is touched by one thread per job, under its
//! own lock, so results do not depend on the thread count or the
//! scheduling. Dropping the pool closes the channels and joins the threads.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{Sender, channel};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;

/// The work to do on each chunk.
pub type JobFn<C> = Arc<dyn Fn(&mut C) + Send + Sync>;

/// One job in flight.
struct Job<C> {
    f: JobFn<C>,
    /// The next chunk to take.
    next: AtomicUsize,
    /// Chunks finished, guarded for the caller's wait.
    done: Mutex<usize>,
    all_done: Condvar,
    /// The first panic of the job, re-raised on the caller's thread.
    panic: Mutex<Option<Box<dyn Any + Send>>>,
}

/// Persistent worker threads over shared chunks of type `C`.
pub struct WorkerPool<C> {
    chunks: Arc<[Mutex<C>]>,
    senders: Vec<Sender<Arc<Job<C>>>>,
    handles: Vec<JoinHandle<()>>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Takes and runs chunks of `job` until none are left.
fn work<C>(chunks: &[Mutex<C>], job: &Job<C>) {
    loop {
        let i = job.next.fetch_add(1, Ordering::Relaxed);
        let Some(chunk) = chunks.get(i) else {
            return;
        };
        let result = catch_unwind(AssertUnwindSafe(|| (job.f)(&mut lock(chunk))));
        if let Err(p) = result {
            lock(&job.panic).get_or_insert(p);
        }
        let mut done = lock(&job.done);
        *done += 1;
        if *done == chunks.len() {
            job.all_done.notify_all();
        }
    }
}

impl<C: Send + 'static> WorkerPool<C> {
    /// A pool over `chunks` with `threads` threads in all (the caller's
    /// included, so `threads - 1` workers; never more than there are
    /// chunks). A worker the OS will not start leaves its share to the
    /// others.
    pub fn new(chunks: Vec<C>, threads: usize) -> Self {
        let chunks: Arc<[Mutex<C>]> = chunks.into_iter().map(Mutex::new).collect();
        let workers = threads.min(chunks.len()).saturating_sub(1);
        let mut senders = Vec::with_capacity(workers);
        let mut handles = Vec::with_capacity(workers);
        for k in 0..workers {
            let (tx, rx) = channel::<Arc<Job<C>>>();
            let shared = chunks.clone();
            let spawned = std::thread::Builder::new()
                .name(format!("bayesteer-batch-{k}"))
                .spawn(move || {
                    while let Ok(job) = rx.recv() {
                        work(&shared, &job);
                    }
                });
            if let Ok(h) = spawned {
                senders.push(tx);
                handles.push(h);
            }
        }
        WorkerPool {
            chunks,
            senders,
            handles,
        }
    }

    /// Threads that work on a job (the caller's included).
    pub fn threads(&self) -> usize {
        self.handles.len() + 1
    }

    /// Number of chunks.
    pub fn len(&self) -> usize {
        self.chunks.len()
    }

    /// Whether the pool has no chunks.
    pub fn is_empty(&self) -> bool {
        self.chunks.is_empty()
    }

    /// Runs `f` once on every chunk and returns when all are done; a panic
    /// in `f` is raised again here.
    pub fn run(&self, f: JobFn<C>) {
        let job = Arc::new(Job {
            f,
            next: AtomicUsize::new(0),
            done: Mutex::new(0),
            all_done: Condvar::new(),
            panic: Mutex::new(None),
        });
        for tx in &self.senders {
            // A worker that is gone leaves its share to the others.
            let _ = tx.send(job.clone());
        }
        work(&self.chunks, &job);
        let mut done = lock(&job.done);
        while *done < self.chunks.len() {
            done = job
                .all_done
                .wait(done)
                .unwrap_or_else(|poisoned| poisoned.into_inner());
        }
        drop(done);
        if let Some(p) = lock(&job.panic).take() {
            resume_unwind(p);
        }
    }

    /// The chunks in order, each locked (no job runs meanwhile: `run`
    /// returns only when every chunk is done).
    pub fn chunks(&self) -> impl Iterator<Item = MutexGuard<'_, C>> {
        self.chunks.iter().map(lock)
    }
}

impl<C> Drop for WorkerPool<C> {
    fn drop(&mut self) {
        self.senders.clear();
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}

impl<C> std::fmt::Debug for WorkerPool<C> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorkerPool")
            .field("chunks", &self.chunks.len())
            .field("threads", &(self.handles.len() + 1))
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chunk that counts what was done to it and holds a token whose
    /// count shows when the pool let go of it.
    struct Counter {
        id: u64,
        value: u64,
        _token: Arc<()>,
    }

    fn pool(n: u64, threads: usize, token: &Arc<()>) -> WorkerPool<Counter> {
        let chunks = (0..n)
            .map(|id| Counter {
                id,
                value: 0,
                _token: token.clone(),
            })
            .collect();
        WorkerPool::new(chunks, threads)
    }

    #[test]
    fn every_chunk_is_done_once_per_run_whatever_the_thread_count() {
        let token = Arc::new(());
        let mut seen = Vec::new();
        for threads in [1, 2, 3, 8] {
            let p = pool(37, threads, &token);
            assert_eq!(p.threads(), threads.min(37));
            for round in 0..50u64 {
                p.run(Arc::new(move |c: &mut Counter| {
                    c.value = c.value.wrapping_mul(31).wrapping_add(c.id * round + 1)
                }));
            }
            seen.push(p.chunks().map(|c| c.value).collect::<Vec<_>>());
        }
        assert!(seen.windows(2).all(|w| w[0] == w[1]));
    }

    #[test]
    fn dropping_the_pool_stops_its_threads() {
        let token = Arc::new(());
        let p = pool(16, 4, &token);
        p.run(Arc::new(|c: &mut Counter| c.value += 1));
        assert_eq!(Arc::strong_count(&token), 17);
        drop(p);
        // Only the joined workers' copies of the chunks could keep these.
        assert_eq!(Arc::strong_count(&token), 1);
    }

    #[test]
    fn a_panic_in_a_job_reaches_the_caller_and_the_pool_goes_on() {
        let token = Arc::new(());
        let p = pool(8, 3, &token);
        let r = catch_unwind(AssertUnwindSafe(|| {
            p.run(Arc::new(|c: &mut Counter| {
                if c.id == 5 {
                    panic!("chunk five");
                }
                c.value += 1;
            }))
        }));
        assert!(r.is_err());
        p.run(Arc::new(|c: &mut Counter| c.value += 1));
        let v: Vec<u64> = p.chunks().map(|c| c.value).collect();
        assert_eq!(v, [2, 2, 2, 2, 2, 1, 2, 2]);
    }
}
