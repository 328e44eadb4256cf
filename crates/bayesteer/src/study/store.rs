//! The study folder as every runner leaves it: which cells are finished
//! (`cells/<id>/result.json` for the same spec), which failed
//! (`cells/<id>/failed.json`), and [`finish`]: merging the cells with the
//! one [`merge`] and writing the report. The local threads and the Ray
//! runner both end here, so the same cells give the same bytes whoever ran
//! them, and a study started by one runner resumes under the other.

use std::path::Path;

use anyhow::{Result, anyhow};

use super::cell::{CellFailure, CellResult, CellSpec, failure_path, result_path};
use super::report::write_report;
use super::runner::StudyPlan;
use super::table::{StudyTable, merge};

/// How many failed cells an error message names before "and N more".
const NAMED_FAILURES: usize = 3;

/// A finished cell's result, if `result.json` is there and is for `spec`.
pub fn finished(out: &Path, spec: &CellSpec) -> Option<CellResult> {
    let text = std::fs::read_to_string(result_path(out, &spec.id())).ok()?;
    let r: CellResult = serde_json::from_str(&text).ok()?;
    (r.spec == *spec).then_some(r)
}

/// A failed cell's record, if `failed.json` is there and is for `spec`.
pub fn failed(out: &Path, spec: &CellSpec) -> Option<CellFailure> {
    let text = std::fs::read_to_string(failure_path(out, &spec.id())).ok()?;
    let f: CellFailure = serde_json::from_str(&text).ok()?;
    (f.spec == *spec).then_some(f)
}

/// The plan's cells with their finished results (all none unless
/// `resume`): the cells left to run are the nones.
pub fn slots(out: &Path, plan: &StudyPlan, resume: bool) -> Vec<Option<CellResult>> {
    plan.cells
        .iter()
        .map(|s| if resume { finished(out, s) } else { None })
        .collect()
}

/// Every cell of the plan as the folder holds it: finished or failed, in
/// grid order. A cell with neither is an error naming it (its runner has
/// not finished).
pub fn load(out: &Path, plan: &StudyPlan) -> Result<(Vec<CellResult>, Vec<CellFailure>)> {
    let (mut cells, mut failures) = (Vec::new(), Vec::new());
    for spec in &plan.cells {
        if let Some(r) = finished(out, spec) {
            cells.push(r);
        } else if let Some(f) = failed(out, spec) {
            failures.push(f);
        } else {
            return Err(anyhow!(
                "cell {} has neither a result.json nor a failed.json for this plan in {}; it has \
                 not run",
                spec.id(),
                out.display()
            ));
        }
    }
    Ok((cells, failures))
}

/// Merges the finished cells and writes README.md, results.csv,
/// results.json and figures/ (failed cells listed apart).
pub fn finish(
    out: &Path,
    plan: &StudyPlan,
    cells: &[CellResult],
    failures: &[CellFailure],
) -> Result<StudyTable> {
    let names: Vec<String> = plan.scenarios.iter().map(|s| s.name.clone()).collect();
    let table = merge(&names, &plan.controllers, &plan.config.horizons_s, cells);
    write_report(out, plan, cells, failures, &table)?;
    Ok(table)
}

/// The error of a study some of whose cells failed, naming the first few.
pub fn failures_error(failures: &[CellFailure], total: usize) -> anyhow::Error {
    let named: Vec<String> = failures
        .iter()
        .take(NAMED_FAILURES)
        .map(|f| format!("{} ({} tries): {}", f.id, f.attempts, f.error))
        .collect();
    let more = failures.len().saturating_sub(NAMED_FAILURES);
    anyhow!(
        "{} of {total} cells failed; the report lists them under \"Failed cells\" and `--resume` \
         runs them again: {}{}",
        failures.len(),
        named.join("; "),
        if more > 0 {
            format!("; and {more} more")
        } else {
            String::new()
        }
    )
}
