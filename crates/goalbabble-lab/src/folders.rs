//! Result folders never mix runs: a folder is written by one goalbabble at a time ([`lock`]), a
//! fresh run or table refuses a folder that holds other results unless told to replace them
//! ([`claim`]), and the stray temporary files of a crash are removed ([`clean_temp_files`]).

use std::io::Write;
use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::config::RawConfig;
use crate::files::checkpoint::{CHECKPOINT, CHECKPOINT_PREV};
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

/// The subfolders of results in `dir`: repetitions (`rep-NNN`) and table rows holding them.
fn result_dirs(dir: &Path) -> Vec<PathBuf> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut out: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .filter(|p| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default();
            name.starts_with("rep-") || crate::table1::method(&name).is_some_and(|_| !result_dirs(p).is_empty())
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
    if RESULT_FILES.iter().any(|f| dir.join(f).exists()) || !result_dirs(dir).is_empty() {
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
/// which case goalbabble's own files and folders in it are removed (others are left alone).
pub fn claim(dir: &Path, force: bool) -> Result<(), FolderError> {
    let Some(what) = holds(dir) else { return Ok(()) };
    if !force {
        return Err(FolderError::Holds {
            dir: dir.display().to_string(),
            what,
        });
    }
    clear(dir)
}

/// Removes goalbabble's files and result folders from `dir`.
pub fn clear(dir: &Path) -> Result<(), FolderError> {
    for f in RESULT_FILES {
        let p = dir.join(f);
        if p.exists() {
            std::fs::remove_file(&p).map_err(io(&p))?;
        }
    }
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "png" || x == "svg") && p.is_file() {
                std::fs::remove_file(&p).map_err(io(&p))?;
            }
        }
    }
    for d in result_dirs(dir) {
        std::fs::remove_dir_all(&d).map_err(io(&d))?;
    }
    Ok(())
}

/// Removes the temporary files a crash left in `dir` (`.NAME.tmpPID` of atomic writes by
/// processes that no longer run); returns how many.
pub fn clean_temp_files(dir: &Path) -> usize {
    let Ok(rd) = std::fs::read_dir(dir) else { return 0 };
    let mut removed = 0;
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        let Some(pid) = name.starts_with('.').then(|| name.rsplit(".tmp").next()).flatten() else {
            continue;
        };
        let stale = name.contains(".tmp") && !pid.is_empty() && pid.chars().all(|c| c.is_ascii_digit()) && !alive(pid);
        if stale && std::fs::remove_file(e.path()).is_ok() {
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
        // A folder with results is refused, replaced with force; other files stay.
        assert_eq!(holds(&tmp), None);
        std::fs::create_dir_all(tmp.join("rep-000")).unwrap();
        std::fs::write(tmp.join("epochs.csv"), "").unwrap();
        std::fs::write(tmp.join("rmse.png"), "").unwrap();
        std::fs::write(tmp.join(".model.json.tmp999999999"), "").unwrap();
        assert!(claim(&tmp, false).unwrap_err().to_string().contains("use --force"));
        claim(&tmp, true).unwrap();
        assert_eq!(holds(&tmp), None);
        assert!(tmp.join("x").exists() && !tmp.join("rep-000").exists() && !tmp.join("rmse.png").exists());
        assert_eq!(clean_temp_files(&tmp), 1);
        let _ = std::fs::remove_dir_all(&tmp);
    }
}
