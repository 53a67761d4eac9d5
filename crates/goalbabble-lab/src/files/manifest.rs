//! `.goalbabble-files`, a result folder's manifest: the names of the files goalbabble wrote into
//! that folder, one per line after a comment line. A result file is recorded before it is written
//! ([`super::write_result`]), so the manifest names every file, and every temporary file, that
//! goalbabble may have left in the folder; `--force`, a re-run and `resume` delete only what it
//! names (`folders`). Each folder has its own manifest: a repetition's folder lists its files, and
//! the folder around it lists the repetition's folder as `rep-000/` ([`record_folder`]).

use std::io::Write;
use std::path::{Path, PathBuf};

use super::FileError;

/// The manifest's file name in a result folder.
pub const MANIFEST: &str = ".goalbabble-files";

/// The manifest's first line.
const HEADER: &str = "# the files goalbabble wrote in this folder, one per line: it deletes these and no others\n";

/// The names `dir`'s manifest lists, in the order recorded; `None` when `dir` has no manifest.
pub fn listed(dir: &Path) -> Result<Option<Vec<String>>, FileError> {
    let path = dir.join(MANIFEST);
    // A manifest that is a link is not one goalbabble wrote: it is not followed.
    match std::fs::symlink_metadata(&path) {
        Ok(m) if m.file_type().is_file() => {}
        Ok(_) => return Ok(None),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => {
            return Err(FileError::Read {
                path: path.display().to_string(),
                message: e.to_string(),
            })
        }
    }
    let text = super::read_text(&path)?;
    let mut names: Vec<String> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#') && !l.is_empty()) {
        if valid(line) && !names.iter().any(|n| n == line) {
            names.push(line.to_string());
        }
    }
    Ok(Some(names))
}

/// Whether `name` can be a listed name: one path component (a folder's with a `/` after it), no
/// line break.
fn valid(name: &str) -> bool {
    let bare = name.strip_suffix('/').unwrap_or(name);
    !bare.is_empty() && bare != "." && bare != ".." && !bare.contains(['/', '\\', '\n', '\r']) && bare != MANIFEST
}

/// Records `name` in `dir`'s manifest (creating `dir` and the manifest as needed); a name already
/// listed is not repeated.
pub fn record(dir: &Path, name: &str) -> Result<(), FileError> {
    let path = dir.join(MANIFEST);
    let err = |e: std::io::Error| FileError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    if !valid(name) {
        return Err(err(std::io::Error::other(format!(
            "{name:?} is not a file name goalbabble writes (one name, no folder)"
        ))));
    }
    if listed(dir)?.is_some_and(|names| names.iter().any(|n| n == name)) {
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(err)?;
    let fresh = !path.exists();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(err)?;
    let line = if fresh {
        format!("{HEADER}{name}\n")
    } else {
        format!("{name}\n")
    };
    // One write of a short line: appends of concurrent writers do not interleave.
    f.write_all(line.as_bytes()).map_err(err)
}

/// Creates the subfolder `dir/name` for results, recorded in `dir`'s manifest as `name/`;
/// returns its path.
pub fn record_folder(dir: &Path, name: &str) -> Result<PathBuf, FileError> {
    record(dir, &format!("{name}/"))?;
    let sub = dir.join(name);
    std::fs::create_dir_all(&sub).map_err(|e| FileError::Write {
        path: sub.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(sub)
}

/// Removes `dir`'s manifest (after the files it lists are gone).
pub fn remove(dir: &Path) -> Result<(), FileError> {
    let path = dir.join(MANIFEST);
    match std::fs::remove_file(&path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(FileError::Write {
            path: path.display().to_string(),
            message: e.to_string(),
        }),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_each_name_once_and_refuses_paths() {
        let dir = std::env::temp_dir().join(format!("goalbabble-manifest-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(listed(&dir).unwrap(), None);
        record(&dir, "epochs.csv").unwrap();
        record(&dir, "model.json").unwrap();
        record(&dir, "epochs.csv").unwrap();
        assert_eq!(listed(&dir).unwrap().unwrap(), vec!["epochs.csv", "model.json"]);
        assert!(record_folder(&dir, "rep-000").unwrap().is_dir());
        assert_eq!(
            listed(&dir).unwrap().unwrap(),
            vec!["epochs.csv", "model.json", "rep-000/"]
        );
        for bad in ["../x", "a/b", "", "..", "../", "a\nb", "a//", MANIFEST] {
            assert!(record(&dir, bad).is_err(), "{bad:?} recorded");
        }
        // Lines a hand edit added that are no file name of this folder are ignored.
        let mut text = std::fs::read_to_string(dir.join(MANIFEST)).unwrap();
        text.push_str("../../home/user/thesis.tex\n/etc/passwd\n");
        std::fs::write(dir.join(MANIFEST), text).unwrap();
        assert_eq!(
            listed(&dir).unwrap().unwrap(),
            vec!["epochs.csv", "model.json", "rep-000/"]
        );
        remove(&dir).unwrap();
        assert_eq!(listed(&dir).unwrap(), None);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
