//! Result folders never mix runs: a folder is written by one goalbabble at a time ([`lock`]), a
//! fresh run or table refuses a folder that holds other results unless told to replace them
//! ([`claim`]), and the stray temporary files of a crash are removed ([`clean_temp_files`]).
//! goalbabble deletes only files its manifests list (`files::manifest`), never through a link.

use std::io::Write;
use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::config::RawConfig;
use crate::files::checkpoint::{CHECKPOINT, CHECKPOINT_PREV};
use crate::files::manifest;
use crate::files::summary::SummaryFile;

/// The lock file's name in a result folder.
pub const LOCK: &str = ".goalbabble.lock";
/// The file that says which table a `table1` folder holds.
pub const TABLE_MARK: &str = "table1.json";

/// The files goalbabble writes into a result folder (figures aside).
const RESULT_FILES: &[&str] = &[
    "summary.json",
    "epochs.csv",
    "model.json",
    "train_targets.csv",
    "test_targets.csv",
    "oarbf_queries.csv",
    "interest.csv",
    "reps.csv",
    CHECKPOINT,
    CHECKPOINT_PREV,
    "index.html",
    "table1.csv",
    "table1.md",
    TABLE_MARK,
];

/// Why a folder cannot be written.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FolderError {
    /// Another goalbabble is writing it.
    #[error("{dir} is being written by another goalbabble (pid {pid}); wait for it, or remove {dir}/{LOCK} if no goalbabble runs there")]
    Locked {
        /// The folder.
        dir: String,
        /// The other process.
        pid: String,
    },
    /// It holds results of something else.
    #[error("{dir} holds {what}; use --force to replace them, or --out for another folder")]
    Holds {
        /// The folder.
        dir: String,
        /// What it holds.
        what: String,
    },
    /// It holds results, but no manifest says which files goalbabble wrote.
    #[error("{dir} holds {what}, but no list of the files goalbabble wrote there ({}, written since version 0.3); goalbabble deletes only files it can show it wrote: move them away yourself, or use --out for another folder", manifest::MANIFEST)]
    Unlisted {
        /// The folder.
        dir: String,
        /// What it holds.
        what: String,
    },
    /// The output path names a file, not a folder.
    #[error("{dir} is a file, not a folder: results go into a folder (give --out a folder's name)")]
    NotAFolder {
        /// The path.
        dir: String,
    },
    /// The folder is a symbolic link.
    #[error("{dir} is a symbolic link; goalbabble does not delete through links: give the folder it points to, or --out for another folder")]
    Link {
        /// The folder.
        dir: String,
    },
    /// A file operation failed.
    #[error("{path}: {message}")]
    Io {
        /// The file or folder.
        path: String,
        /// The OS error.
        message: String,
    },
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> FolderError + '_ {
    move |e| FolderError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// A folder's lock: while it lives, no other goalbabble writes the folder. Dropping it removes the
/// lock file.
#[derive(Debug)]
pub struct Lock {
    path: PathBuf,
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Whether process `pid` is running (Linux: `/proc/PID`; elsewhere assumed running).
fn alive(pid: &str) -> bool {
    if !cfg!(target_os = "linux") {
        return true;
    }
    pid.parse::<u32>()
        .is_ok_and(|p| Path::new(&format!("/proc/{p}")).exists())
}

/// Locks `dir` (creating it) for this process. A lock left by a process that no longer runs is
/// taken over; `note` hears about it.
pub fn lock(dir: &Path, note: &mut dyn FnMut(String)) -> Result<Lock, FolderError> {
    // The path, or the first of its parents that exists, must be a folder.
    if let Some(file) = dir.ancestors().find(|a| a.exists()).filter(|a| !a.is_dir()) {
        return Err(FolderError::NotAFolder {
            dir: file.display().to_string(),
        });
    }
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let path = dir.join(LOCK);
    for _ in 0..2 {
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&path) {
            Ok(mut f) => {
                f.write_all(std::process::id().to_string().as_bytes())
                    .map_err(io(&path))?;
                return Ok(Lock { path });
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                let pid = std::fs::read_to_string(&path).unwrap_or_default().trim().to_string();
                if alive(&pid) && pid != std::process::id().to_string() {
                    return Err(FolderError::Locked {
                        dir: dir.display().to_string(),
                        pid,
                    });
                }
                note(format!(
                    "{} was left by a goalbabble that no longer runs (pid {pid}); taking it over",
                    path.display()
                ));
                std::fs::remove_file(&path).map_err(io(&path))?;
            }
            Err(e) => return Err(io(&path)(e)),
        }
    }
    Err(FolderError::Locked {
        dir: dir.display().to_string(),
        pid: "unknown".into(),
    })
}

/// The subfolders of `dir` that hold results: repetitions (`rep-NNN`) and table rows holding them.
fn result_dirs(dir: &Path) -> Vec<PathBuf> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut out: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_dir()))
        .filter(|p| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default();
            (name.starts_with("rep-") || crate::table1::method(&name).is_some()) && holds(p).is_some()
        })
        .collect();
    out.sort();
    out
}

/// What `dir` holds of goalbabble's, described; `None` when it holds no results.
pub fn holds(dir: &Path) -> Option<String> {
    if dir.join(TABLE_MARK).exists() || dir.join("table1.csv").exists() {
        return Some("the results of a `goalbabble table1`".into());
    }
    if let Ok(s) = SummaryFile::read(dir) {
        return Some(format!("the results of the run {:?}", s.name()));
    }
    if dir.join(CHECKPOINT).exists() || dir.join(CHECKPOINT_PREV).exists() {
        return Some(format!(
            "an unfinished run (continue it with `goalbabble resume {}`)",
            dir.display()
        ));
    }
    let listed = manifest::listed(dir).ok().flatten().unwrap_or_default();
    if RESULT_FILES.iter().any(|f| dir.join(f).exists())
        || listed.iter().any(|n| dir.join(n.trim_end_matches('/')).exists())
        || !result_dirs(dir).is_empty()
    {
        return Some("goalbabble's result files".into());
    }
    None
}

/// Whether `dir` holds the finished results of exactly this simulated run: the same config
/// (seed included) and number of repetitions, learned without a remote robot. Running it again
/// writes the same files, so it may replace them without `--force`.
pub fn holds_same_run(dir: &Path, raw: &RawConfig, reps: u64) -> bool {
    use crate::files::checkpoint::CheckpointFile;
    let same = match SummaryFile::read(dir) {
        Ok(SummaryFile::Run(s)) => reps == 1 && s.config == *raw,
        Ok(SummaryFile::Repetitions(s)) => reps == s.reps as u64 && s.config == *raw,
        Err(_) => false,
    };
    let cp = dir.join(CHECKPOINT);
    same && (!cp.exists() || CheckpointFile::read(&cp).is_ok_and(|c| c.robot.is_none() && c.finished))
}

/// Makes `dir` ready for fresh results: refuses a folder that holds results unless `force`, in
/// which case the files goalbabble wrote there are removed (others are left alone).
pub fn claim(dir: &Path, force: bool) -> Result<(), FolderError> {
    let Some(what) = holds(dir) else { return Ok(()) };
    if !force {
        return Err(FolderError::Holds {
            dir: dir.display().to_string(),
            what,
        });
    }
    let is_link = std::fs::symlink_metadata(dir).is_ok_and(|m| m.file_type().is_symlink());
    if is_link {
        return Err(FolderError::Link {
            dir: dir.display().to_string(),
        });
    }
    if !dir.join(manifest::MANIFEST).exists() {
        return Err(FolderError::Unlisted {
            dir: dir.display().to_string(),
            what,
        });
    }
    clear(dir)
}

/// The subfolders of `dir` its manifest lists (as `NAME/`) that are real folders, not links.
fn written_subfolders(dir: &Path) -> Vec<PathBuf> {
    let listed = manifest::listed(dir).ok().flatten().unwrap_or_default();
    listed
        .iter()
        .filter_map(|n| n.strip_suffix('/'))
        .map(|n| dir.join(n))
        .filter(|p| std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_dir()))
        .collect()
}

/// Whether `path` is a regular file (a link is not, whatever it points to).
fn regular_file(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_file())
}

/// Removes from `dir` the files its manifest lists, then the manifest; the same in every
/// subfolder goalbabble wrote into, and that subfolder too when nothing else is left in it.
/// Files not listed, and links, are never touched.
pub fn clear(dir: &Path) -> Result<(), FolderError> {
    for sub in written_subfolders(dir) {
        clear(&sub)?;
        // Removed only when empty: a user's file in it keeps it.
        let _ = std::fs::remove_dir(&sub);
    }
    let listed = manifest::listed(dir).map_err(|e| FolderError::Io {
        path: dir.join(manifest::MANIFEST).display().to_string(),
        message: e.to_string(),
    })?;
    for name in listed.unwrap_or_default().iter().filter(|n| !n.ends_with('/')) {
        let p = dir.join(name);
        if regular_file(&p) {
            std::fs::remove_file(&p).map_err(io(&p))?;
        }
    }
    manifest::remove(dir).map_err(|e| FolderError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })
}

/// Removes the temporary files a crash left in `dir` and the subfolders goalbabble wrote into
/// (`.goalbabble-tmpPID.NAME` of a process that no longer runs, `NAME` listed in the folder's
/// manifest); returns how many.
pub fn clean_temp_files(dir: &Path) -> usize {
    let mut removed: usize = written_subfolders(dir).iter().map(|d| clean_temp_files(d)).sum();
    let listed = manifest::listed(dir).ok().flatten().unwrap_or_default();
    let Ok(rd) = std::fs::read_dir(dir) else { return removed };
    for e in rd.flatten() {
        let file_name = e.file_name().to_string_lossy().to_string();
        let Some((pid, name)) = crate::files::temp_of(&file_name) else {
            continue;
        };
        let stale = pid != std::process::id() && !alive(&pid.to_string());
        if stale
            && listed.iter().any(|n| n == name)
            && regular_file(&e.path())
            && std::fs::remove_file(e.path()).is_ok()
        {
            removed += 1;
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_writer_per_folder_and_no_mixing() {
        let tmp = std::env::temp_dir().join(format!("goalbabble-folders-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&tmp);
        let mut notes = Vec::new();
        let first = lock(&tmp, &mut |n| notes.push(n)).unwrap();
        // A lock of a running process (ours stands in for another: pid 1 runs on Linux).
        std::fs::write(tmp.join("x"), "").unwrap();
        drop(first);
        assert!(!tmp.join(LOCK).exists(), "dropping the lock removes it");
        std::fs::write(tmp.join(LOCK), "1").unwrap();
        if cfg!(target_os = "linux") {
            assert!(matches!(lock(&tmp, &mut |_| {}), Err(FolderError::Locked { .. })));
        }
        // A stale lock is taken over.
        std::fs::write(tmp.join(LOCK), "999999999").unwrap();
        let l = lock(&tmp, &mut |n| notes.push(n)).unwrap();
        assert!(notes.iter().any(|n| n.contains("no longer runs")), "{notes:?}");
        drop(l);
        // A folder with results is refused, replaced with force: goalbabble's files go, the
        // user's stay, whatever their names.
        assert_eq!(holds(&tmp), None);
        let rep = manifest::record_folder(&tmp, "rep-000").unwrap();
        crate::files::write_result(&rep, "epochs.csv", b"").unwrap();
        crate::files::write_result(&tmp, "epochs.csv", b"").unwrap();
        crate::files::write_result(&tmp, "rmse.png", b"").unwrap();
        std::fs::write(tmp.join("holiday_photo.png"), "").unwrap();
        std::fs::create_dir_all(tmp.join("rep-042")).unwrap();
        std::fs::write(tmp.join("rep-042/thesis.tex"), "").unwrap();
        std::fs::write(rep.join("notes.txt"), "").unwrap();
        // Temporary files: a dead writer's of a listed file go, a user's look-alike stays.
        std::fs::write(tmp.join(".goalbabble-tmp999999999.epochs.csv"), "").unwrap();
        std::fs::write(tmp.join(".goalbabble-tmp999999999.thesis.tex"), "").unwrap();
        std::fs::write(tmp.join(".thesis.tex.tmp99"), "").unwrap();
        assert_eq!(clean_temp_files(&tmp), 1);
        assert!(tmp.join(".goalbabble-tmp999999999.thesis.tex").exists() && tmp.join(".thesis.tex.tmp99").exists());
        assert!(claim(&tmp, false).unwrap_err().to_string().contains("use --force"));
        claim(&tmp, true).unwrap();
        assert_eq!(holds(&tmp), None);
        for kept in ["x", "holiday_photo.png", "rep-042/thesis.tex", "rep-000/notes.txt"] {
            assert!(tmp.join(kept).exists(), "{kept} was deleted");
        }
        for gone in ["epochs.csv", "rmse.png", "rep-000/epochs.csv", manifest::MANIFEST] {
            assert!(!tmp.join(gone).exists(), "{gone} was left");
        }
        // Results without a manifest (an older version's) are not deleted, even with force.
        std::fs::write(tmp.join("summary.json"), "{}").unwrap();
        assert!(matches!(claim(&tmp, true), Err(FolderError::Unlisted { .. })));
        assert!(tmp.join("summary.json").exists());
        // Through a link, nothing is deleted.
        #[cfg(unix)]
        {
            let target = tmp.join("target");
            crate::files::write_result(&target, "epochs.csv", b"").unwrap();
            let link = tmp.join("link");
            std::os::unix::fs::symlink(&target, &link).unwrap();
            assert!(matches!(claim(&link, true), Err(FolderError::Link { .. })));
            assert!(target.join("epochs.csv").exists());
        }
        let _ = std::fs::remove_dir_all(&tmp);
    }
}
