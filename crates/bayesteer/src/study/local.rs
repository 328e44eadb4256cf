//! The local runner: the plan's cells on `jobs` threads of this process
//! (results do not depend on the count), finished cells skipped with
//! `resume`, a failing cell tried once more and then recorded as failed;
//! then [`super::store::finish`], as every runner.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Result;

use super::cell::{CellFailure, CellResult, record_failure, run_cell};
use super::runner::{StudyJob, StudyOutcome, prepare};
use super::store::{failures_error, finish, slots};

/// Tries of a cell before it is recorded as failed.
pub const ATTEMPTS: u32 = 2;

fn outcome_word(r: &CellResult) -> &'static str {
    if r.report.crashed {
        "crashed"
    } else if r.report.completed {
        "completed"
    } else {
        "time limit"
    }
}

/// Runs the study; `say` gets a line per stage and per finished cell. A
/// study with failed cells writes its report and then returns an error
/// naming them.
pub fn study(job: &StudyJob, say: &mut (dyn FnMut(&str) + Send)) -> Result<StudyOutcome> {
    let plan = prepare(job, say)?;
    let mut slots = slots(&job.out, &plan, job.resume);
    let todo: Vec<usize> = (0..slots.len()).filter(|&i| slots[i].is_none()).collect();
    say(&format!(
        "cells: {} in the grid, {} to run",
        plan.cells.len(),
        todo.len()
    ));
    let workers = match job.jobs {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    };
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<(usize, Result<CellResult, CellFailure>)>> = Mutex::new(Vec::new());
    let said = Mutex::new(0usize);
    let say_lock = Mutex::new(say);
    let tell = |line: String| {
        if let Ok(mut say) = say_lock.lock() {
            say(&line);
        }
    };
    std::thread::scope(|scope| {
        for _ in 0..workers.min(todo.len()).max(1) {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some(&i) = todo.get(k) else { break };
                    let spec = &plan.cells[i];
                    let mut attempt = 1;
                    let r = loop {
                        match run_cell(spec, &job.out) {
                            Ok(r) => break Ok(r),
                            Err(e) if attempt < ATTEMPTS => {
                                tell(format!(
                                    "{}: failed (try {attempt} of {ATTEMPTS}), trying again: {e:#}",
                                    spec.id()
                                ));
                                attempt += 1;
                            }
                            Err(e) => {
                                let error = format!("{e:#}");
                                let failure = CellFailure {
                                    id: spec.id(),
                                    spec: spec.clone(),
                                    error: match record_failure(&job.out, spec, &error, attempt) {
                                        Ok(()) => error,
                                        Err(w) => format!("{error} (and its record: {w:#})"),
                                    },
                                    attempts: attempt,
                                };
                                break Err(failure);
                            }
                        }
                    };
                    let what = match &r {
                        Ok(c) => outcome_word(c).to_string(),
                        Err(f) => format!("failed: {}", f.error),
                    };
                    if let Ok(mut n) = said.lock() {
                        *n += 1;
                        tell(format!("[{}/{}] {}: {what}", *n, todo.len(), spec.id()));
                    }
                    if let Ok(mut d) = done.lock() {
                        d.push((i, r));
                    }
                }
            });
        }
    });
    let ran = todo.len();
    let mut failures = Vec::new();
    for (i, r) in done
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a cell worker panicked"))?
    {
        match r {
            Ok(c) => slots[i] = Some(c),
            Err(f) => failures.push((i, f)),
        }
    }
    failures.sort_by_key(|(i, _)| *i);
    let failures: Vec<CellFailure> = failures.into_iter().map(|(_, f)| f).collect();
    let cells: Vec<CellResult> = slots.into_iter().flatten().collect();
    if cells.len() + failures.len() != plan.cells.len() {
        anyhow::bail!("a cell did not run");
    }
    let table = finish(&job.out, &plan, &cells, &failures)?;
    if !failures.is_empty() {
        return Err(failures_error(&failures, plan.cells.len()));
    }
    Ok(StudyOutcome {
        plan,
        cells,
        table,
        ran,
    })
}
