//! Output files of the pipelines: refusing to overwrite what a user made
//! (unless forced), creating folders, and the names of the files written
//! beside a main output.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// Fails if any of `paths` exists and `force` is false, naming the first.
pub fn check_free<P: AsRef<Path>>(paths: &[P], force: bool) -> Result<()> {
    if force {
        return Ok(());
    }
    for p in paths.iter().map(AsRef::as_ref) {
        if p.exists() {
            bail!(
                "{} already exists; refusing to overwrite it (pass --force to replace it)",
                p.display()
            );
        }
    }
    Ok(())
}

/// Creates the parent folder of `path` if needed, with a clear error.
pub fn ensure_parent(path: &Path) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the folder {}", dir.display()))?;
    }
    Ok(())
}

/// `path` with its extension replaced by `suffix` (which may contain
/// dots): `models/bnn.safetensors` + `loss.csv` = `models/bnn.loss.csv`.
pub fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    path.with_file_name(format!("{stem}.{suffix}"))
}

/// Writes `bytes` to `path` via a temporary file and a rename, so a reader
/// never sees half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    ensure_parent(path)?;
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    let tmp = path.with_file_name(name);
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} into place", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn siblings_replace_the_extension() {
        assert_eq!(
            sibling(Path::new("models/bnn.safetensors"), "loss.csv"),
            PathBuf::from("models/bnn.loss.csv")
        );
    }

    #[test]
    fn existing_files_are_refused_unless_forced() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.txt");
        std::fs::write(&p, "mine").unwrap();
        let e = check_free(std::slice::from_ref(&p), false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.txt") && e.contains("--force"), "{e}");
        check_free(&[p], true).unwrap();
    }
}
