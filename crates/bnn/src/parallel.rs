//! Deterministic fan-out of per-chunk work over `threads` scoped threads.
//! Every chunk's result lands in its own buffer and the caller reduces the
//! buffers in chunk order, so the result never depends on the thread count.

/// Runs `f(chunk_index, chunk)` for every chunk, on up to `threads` threads
/// (contiguous groups of chunks per thread). With one thread, in order on
/// the caller's thread.
pub(crate) fn for_each_chunk<C: Send, F>(threads: usize, chunks: &mut [C], f: F)
where
    F: Fn(usize, &mut C) + Sync,
{
    if threads <= 1 || chunks.len() <= 1 {
        for (i, c) in chunks.iter_mut().enumerate() {
            f(i, c);
        }
        return;
    }
    let per = chunks.len().div_ceil(threads.min(chunks.len()));
    let f = &f;
    std::thread::scope(|s| {
        for (g, group) in chunks.chunks_mut(per).enumerate() {
            s.spawn(move || {
                for (j, c) in group.iter_mut().enumerate() {
                    f(g * per + j, c);
                }
            });
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_chunk_runs_once_with_its_index() {
        for threads in 1..5 {
            let mut v = vec![0usize; 7];
            for_each_chunk(threads, &mut v, |i, c| *c += i + 1);
            assert_eq!(v, (1..8).collect::<Vec<_>>());
        }
    }
}
