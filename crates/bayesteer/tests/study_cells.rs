//! The study's cells as other runners (Ray workers) use them: a cell spec
//! survives JSON unchanged, a cell run into a worker's scratch folder
//! writes the same bytes as the local runner's, and a failed cell (a
//! recorded failure, or one the local runner tried twice) is reported
//! apart and run again on resume, giving back the same report.

use std::path::{Path, PathBuf};

use bayesteer::study::cell::{failure_path, record_failure, result_path};
use bayesteer::study::store::{finish, load};
use bayesteer::study::{CellSpec, StudyConfig, StudyJob, prepare, run_cell_in, study};

use crate::study_common;

fn tiny() -> String {
    study_common::tiny(r#""longmere""#, r#""bnn-std", "bnn-alone""#, 4.0)
}

const FILES: [&str; 5] = [
    "drive.mcap",
    "job.json",
    "report.json",
    "ticks.csv",
    "result.json",
];

fn job(out: &Path, resume: bool) -> StudyJob {
    StudyJob {
        config: StudyConfig::from_toml(&tiny(), "tiny").unwrap(),
        out: out.to_path_buf(),
        jobs: 2,
        force: false,
        resume,
    }
}

fn bytes(p: PathBuf) -> Vec<u8> {
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn cells_cross_processes_and_folders_unchanged_and_failures_resume() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let done = study(&job(&out, false), &mut |_| {}).unwrap();
    assert_eq!(done.ran, 6);

    // The plan again (nothing retrained on resume): every spec is the
    // same after a trip through JSON, floats included.
    let plan = prepare(&job(&out, true), &mut |_| {}).unwrap();
    assert_eq!(plan.cells.len(), 6, "with the expert's");
    for spec in &plan.cells {
        let back: CellSpec = serde_json::from_str(&serde_json::to_string(spec).unwrap()).unwrap();
        assert_eq!(&back, spec, "{}", spec.id());
    }

    // A cell run into a scratch folder, as a Ray worker does: the same
    // bytes as the local runner wrote into the study folder.
    let scratch = dir.path().join("scratch");
    let spec = &plan.cells[1];
    let model = bytes(spec.model_file.clone());
    let r = run_cell_in(spec, &model, &out, &scratch).unwrap();
    assert_eq!(r.folder, format!("cells/{}", spec.id()));
    for f in FILES {
        assert_eq!(
            bytes(scratch.join(&r.folder).join(f)),
            bytes(out.join(&r.folder).join(f)),
            "{f}"
        );
    }
    // Another model's bytes are refused, naming the digests.
    let e = run_cell_in(spec, b"not a model", &out, &scratch).unwrap_err();
    assert!(format!("{e:#}").contains("digest"), "{e:#}");

    // A cell that failed: left out of the tables, listed apart.
    let before: Vec<Vec<u8>> = ["README.md", "results.csv", "results.json"]
        .iter()
        .map(|f| bytes(out.join(f)))
        .collect();
    let lost = &plan.cells[2];
    std::fs::remove_file(result_path(&out, &lost.id())).unwrap();
    record_failure(&out, lost, "the worker ran out of luck", 2).unwrap();
    let (cells, failures) = load(&out, &plan).unwrap();
    assert_eq!((cells.len(), failures.len()), (5, 1));
    assert_eq!(failures[0].id, lost.id());
    finish(&out, &plan, &cells, &failures).unwrap();
    let readme = String::from_utf8(bytes(out.join("README.md"))).unwrap();
    assert!(readme.contains("## Failed cells"), "{readme}");
    assert!(readme.contains("the worker ran out of luck"));
    let results: serde_json::Value =
        serde_json::from_slice(&bytes(out.join("results.json"))).unwrap();
    assert_eq!(results["failed"][0]["id"], lost.id().as_str());
    assert_ne!(bytes(out.join("results.csv")), before[1]);

    // Resume runs the failed cell only and gives back the same report.
    let again = study(&job(&out, true), &mut |_| {}).unwrap();
    assert_eq!(again.ran, 1);
    assert!(!failure_path(&out, &lost.id()).exists());
    for (f, old) in ["README.md", "results.csv", "results.json"]
        .iter()
        .zip(&before)
    {
        assert_eq!(&bytes(out.join(f)), old, "{f} after resuming");
    }

    // A cell the local runner cannot write (a file where its folder goes):
    // tried twice, reported apart, and the study's error names it.
    let blocked = &plan.cells[3];
    let folder = out.join("cells").join(blocked.id());
    std::fs::remove_dir_all(&folder).unwrap();
    std::fs::write(&folder, b"in the way").unwrap();
    let mut lines: Vec<String> = Vec::new();
    let e = study(&job(&out, true), &mut |l| lines.push(l.to_string())).unwrap_err();
    assert!(format!("{e:#}").contains(&blocked.id()), "{e:#}");
    assert!(lines.iter().any(|l| l.contains("try 1 of 2")), "{lines:?}");
    let readme = String::from_utf8(bytes(out.join("README.md"))).unwrap();
    assert!(readme.contains("## Failed cells") && readme.contains(&blocked.id()));
    std::fs::remove_file(&folder).unwrap();
    assert_eq!(study(&job(&out, true), &mut |_| {}).unwrap().ran, 1);
    assert_eq!(bytes(out.join("results.csv")), before[1]);

    // A cell with neither a result nor a failure has not run: named.
    std::fs::remove_file(result_path(&out, &lost.id())).unwrap();
    let e = load(&out, &plan).unwrap_err().to_string();
    assert!(e.contains(&lost.id()), "{e}");
}
