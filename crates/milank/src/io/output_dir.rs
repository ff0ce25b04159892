//! Output directories, written atomically and never over a user's files.
//!
//! # Rules
//! - Files are written into a temporary sibling `.<name>.tmp-<pid>` and the directory is
//!   renamed onto `DIR` only when complete (a crash never leaves a half-written `DIR`).
//! - Every directory milank writes holds the marker file [`MARKER`]. An existing `DIR` is
//!   replaced only when it is empty or holds that marker (or, from milank versions before the
//!   marker, a `summary.json` / `map.json` / `report.json` naming `"milank_version"`); any
//!   other directory is refused (exit 2) unless [`Replace::Force`] is given.
//! - Never, even forced: a `DIR` that contains the case file or the working directory (those
//!   would be deleted with it), a `DIR` that is not a directory.
//! - The temporaries of processes that no longer run (killed with SIGKILL, a crash) are
//!   removed by the next run to the same `DIR`; a program's SIGINT / SIGTERM handler removes the
//!   process's own ([`remove_live_temporaries`]).
//! - Concurrent runs to one `DIR`: each commits its complete directory; the last rename wins
//!   and both succeed. Removing the replaced directory is best effort: if it fails, the new
//!   output is in place all the same (a warning names the leftover).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::{Error, Result};

/// The marker file of a milank output directory.
pub const MARKER: &str = ".milank-output";

/// The identity file of a sweep directory (`io::sweep_output::IDENTITY`): a directory that
/// holds it carries a sweep's journal of finished points, and its lock while a sweep writes.
pub(crate) const SWEEP_IDENTITY: &str = ".milank-sweep";

/// Attempts at the rename dance of [`OutputDir::commit`] when other runs move `DIR`
/// concurrently.
const COMMIT_ATTEMPTS: usize = 50;

/// Whether an existing directory that milank did not write may be replaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Replace {
    /// Only directories milank wrote (default).
    #[default]
    OwnOnly,
    /// Any directory (`--force`), still never one holding the case file or the working
    /// directory.
    Force,
}

fn io_err(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

/// Temporaries of this process, removed on SIGINT / SIGTERM.
static LIVE_TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Removes this process's temporary output directories (those of output directories not
/// yet committed) and returns how many were removed. A program calls it from its SIGINT /
/// SIGTERM handler (the `milank` command does) so that an interrupted run leaves no
/// temporary behind; the library installs no handler itself.
pub fn remove_live_temporaries() -> usize {
    let mut removed = 0;
    if let Ok(list) = LIVE_TEMPORARIES.lock() {
        for p in list.iter() {
            removed += usize::from(fs::remove_dir_all(p).is_ok());
        }
    }
    removed
}

/// Whether the existing `dir` may be replaced as far as sweeps are concerned: a sweep
/// directory (finished or not) only with [`Replace::Force`], and never while a sweep holds
/// its lock. The reason otherwise.
fn sweep_dir_refusal(dir: &Path, replace: Replace) -> Option<String> {
    let id = dir.join(SWEEP_IDENTITY);
    if fs::symlink_metadata(&id).is_err() {
        return None;
    }
    if replace != Replace::Force {
        return Some(format!(
            "is a sweep directory (it has {SWEEP_IDENTITY} and the journal of its finished \
             points); choose another directory, or give --force to replace it"
        ));
    }
    let held = match fs::File::open(&id) {
        Ok(f) => matches!(f.try_lock(), Err(fs::TryLockError::WouldBlock)),
        Err(_) => false,
    };
    held.then(|| {
        "a milank sweep is writing it now (it holds the sweep's lock): it is not replaced, \
         even with --force"
            .to_string()
    })
}

/// Whether `dir` (existing) was written by milank.
pub fn is_milank_dir(dir: &Path) -> bool {
    if dir.join(MARKER).is_file() {
        return true;
    }
    ["summary.json", "map.json", "report.json"]
        .iter()
        .any(|f| fs::read_to_string(dir.join(f)).is_ok_and(|t| t.contains("\"milank_version\"")))
}

fn is_empty_dir(dir: &Path) -> bool {
    fs::read_dir(dir).is_ok_and(|mut d| d.next().is_none())
}

/// `p` made absolute and normalised (without touching the file system beyond
/// `canonicalize` of what exists).
fn absolute(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    let base = std::env::current_dir().unwrap_or_default();
    let joined = base.join(p);
    // Canonicalise the longest existing ancestor, then append the rest.
    let mut existing = joined.as_path();
    let mut rest = Vec::new();
    while !existing.exists() {
        match (existing.parent(), existing.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                existing = parent;
            }
            _ => break,
        }
    }
    let mut out = existing
        .canonicalize()
        .unwrap_or_else(|_| existing.to_path_buf());
    for r in rest.iter().rev() {
        out.push(r);
    }
    out
}

/// The first directory at or under `dir` (links not followed) whose permissions forbid
/// writing: removing a replaced output needs write permission on each of its directories,
/// and the permission is the user's word that the directory is not to be changed.
fn read_only_dir_in(dir: &Path) -> Option<PathBuf> {
    let meta = fs::symlink_metadata(dir).ok()?;
    if !meta.is_dir() {
        return None;
    }
    if meta.permissions().readonly() {
        return Some(dir.to_path_buf());
    }
    fs::read_dir(dir)
        .ok()?
        .flatten()
        .find_map(|e| read_only_dir_in(&e.path()))
}

/// Whether process `pid` runs (Linux: /proc; elsewhere assumed running, so nothing is removed).
fn process_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Removes `.<name>.tmp-<pid>` and `.<name>.old-<pid>` siblings left by dead processes.
fn remove_stale_temporaries(parent: &Path, name: &str) {
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().to_string();
        for kind in [".tmp-", ".old-"] {
            let prefix = format!(".{name}{kind}");
            if let Some(pid) = file.strip_prefix(&prefix) {
                let pid = pid.split('-').next().unwrap_or("");
                if let Ok(pid) = pid.parse::<u32>() {
                    if pid != std::process::id() && !process_alive(pid) {
                        let _ = fs::remove_dir_all(e.path());
                    }
                }
            }
        }
    }
}

/// A directory being written; renamed onto its final name by [`OutputDir::commit`].
#[derive(Debug)]
pub struct OutputDir {
    final_path: PathBuf,
    tmp_path: PathBuf,
    committed: bool,
    replace: Replace,
    protected: Vec<PathBuf>,
}

impl OutputDir {
    /// Starts writing `dir` (created on commit, or replacing a directory milank wrote).
    /// `protected` are files that must survive (the case file): a `dir` holding one is
    /// refused. Checks everything that can be checked before a long run: that `dir` may be
    /// replaced, and that its parent is writable (the temporary directory is created now).
    pub fn create(dir: &Path, replace: Replace, protected: &[&Path]) -> Result<OutputDir> {
        let refuse =
            |m: String| Error::Argument(format!("output directory {}: {m}", dir.display()));
        let name = dir
            .file_name()
            .ok_or_else(|| refuse("not a directory name".into()))?
            .to_string_lossy()
            .to_string();
        if name == "." || name == ".." {
            return Err(refuse("not a directory name".into()));
        }
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if dir.exists() && !dir.is_dir() {
            return Err(refuse("exists and is not a directory".into()));
        }
        let abs = absolute(dir);
        let cwd = std::env::current_dir().ok().map(|c| absolute(&c));
        if cwd.as_ref().is_some_and(|c| c.starts_with(&abs)) {
            return Err(refuse(
                "contains the working directory, which replacing it would delete".into(),
            ));
        }
        let protected: Vec<PathBuf> = protected.iter().map(|p| absolute(p)).collect();
        if let Some(p) = protected.iter().find(|p| p.starts_with(&abs)) {
            return Err(refuse(format!(
                "contains {}, which replacing it would delete",
                p.display()
            )));
        }
        if let Some(why) = dir
            .is_dir()
            .then(|| sweep_dir_refusal(dir, replace))
            .flatten()
        {
            return Err(refuse(why));
        }
        if dir.is_dir() && !is_empty_dir(dir) && !is_milank_dir(dir) && replace != Replace::Force {
            return Err(refuse(format!(
                "exists and was not written by milank (it has no {MARKER}); choose another \
                 directory, or give --force to replace it"
            )));
        }
        if let Some(ro) = dir.is_dir().then(|| read_only_dir_in(dir)).flatten() {
            return Err(refuse(format!(
                "{} is read-only, so the directory replaced could not be removed; milank \
                 leaves a write-protected directory alone: make it writable (chmod -R u+w) \
                 or choose another directory",
                ro.display()
            )));
        }
        if !parent.is_dir() {
            fs::create_dir_all(&parent).map_err(|e| io_err(&parent, e))?;
        }
        remove_stale_temporaries(&parent, &name);
        let tmp_path = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        if tmp_path.exists() {
            fs::remove_dir_all(&tmp_path).map_err(|e| io_err(&tmp_path, e))?;
        }
        fs::create_dir(&tmp_path).map_err(|e| io_err(&tmp_path, e))?;
        if let Ok(mut l) = LIVE_TEMPORARIES.lock() {
            l.push(tmp_path.clone());
        }
        let out = OutputDir {
            final_path: dir.to_path_buf(),
            tmp_path,
            committed: false,
            replace,
            protected,
        };
        out.write(
            MARKER,
            b"written by milank; this directory is replaced by the next run to it\n",
        )?;
        Ok(out)
    }

    /// Path of a file inside the directory being written.
    pub fn file(&self, name: &str) -> PathBuf {
        self.tmp_path.join(name)
    }

    /// The path of output file `name`, which must be a plain file name.
    fn checked_file(&self, name: &str) -> Result<PathBuf> {
        if name.is_empty() || name.contains(['/', '\\']) || name == "." || name == ".." {
            return Err(Error::Argument(format!(
                "\"{name}\" is not a plain file name for an output file"
            )));
        }
        Ok(self.file(name))
    }

    /// Writes a whole file (`name` must be a plain file name).
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        let p = self.checked_file(name)?;
        let mut f = fs::File::create(&p).map_err(|e| io_err(&p, e))?;
        f.write_all(bytes).map_err(|e| io_err(&p, e))?;
        f.sync_all().map_err(|e| io_err(&p, e))
    }

    /// Writes a file through a buffered writer (large tables are streamed, not built in
    /// memory first).
    pub fn write_with(
        &self,
        name: &str,
        fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> Result<()> {
        let p = self.checked_file(name)?;
        let f = fs::File::create(&p).map_err(|e| io_err(&p, e))?;
        let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
        fill(&mut w).map_err(|e| io_err(&p, e))?;
        let f = w.into_inner().map_err(|e| io_err(&p, e.into_error()))?;
        f.sync_all().map_err(|e| io_err(&p, e))
    }

    /// Moves the finished directory onto its final name (replacing an older one that milank
    /// wrote). Returns the directory and, when the replaced directory could not be removed,
    /// a warning naming it (the new output is in place).
    pub fn commit(mut self) -> Result<(PathBuf, Option<String>)> {
        let final_path = self.final_path.clone();
        let name = final_path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let mut leftovers = Vec::new();
        let mut last_err = None;
        for attempt in 0..COMMIT_ATTEMPTS {
            match fs::rename(&self.tmp_path, &final_path) {
                Ok(()) => {
                    self.committed = true;
                    if let Ok(mut l) = LIVE_TEMPORARIES.lock() {
                        l.retain(|p| p != &self.tmp_path);
                    }
                    let mut warning = None;
                    for old in leftovers {
                        if let Err(e) = fs::remove_dir_all(&old) {
                            warning = Some(format!(
                                "the replaced output {} could not be removed ({e}); the new \
                                 output is in {}",
                                PathBuf::from(&old).display(),
                                final_path.display()
                            ));
                        }
                    }
                    return Ok((final_path, warning));
                }
                Err(_) if sweep_dir_refusal(&final_path, self.replace).is_some() => {
                    // A sweep came to DIR after create's check.
                    let why = sweep_dir_refusal(&final_path, self.replace).unwrap_or_default();
                    return Err(Error::Argument(format!(
                        "output directory {}: {why}",
                        final_path.display()
                    )));
                }
                Err(e) if final_path.exists() => {
                    // Someone's DIR is there: move it aside if milank wrote it (or if forced
                    // and it is the one checked at create), then try again.
                    let allowed = is_milank_dir(&final_path)
                        || is_empty_dir(&final_path)
                        || (self.replace == Replace::Force
                            && !self
                                .protected
                                .iter()
                                .any(|p| p.starts_with(absolute(&final_path))));
                    if !allowed {
                        return Err(Error::Argument(format!(
                            "output directory {}: was replaced by a directory milank did not \
                             write while this run was working; nothing was changed",
                            final_path.display()
                        )));
                    }
                    let old = final_path
                        .with_file_name(format!(".{name}.old-{}-{attempt}", std::process::id()));
                    match fs::rename(&final_path, &old) {
                        Ok(()) => leftovers.push(old),
                        // Moved away meanwhile by a concurrent run: try again.
                        Err(e2) if e2.kind() == std::io::ErrorKind::NotFound => {}
                        Err(e2) => return Err(io_err(&final_path, e2)),
                    }
                    last_err = Some(e);
                }
                Err(e) => return Err(io_err(&final_path, e)),
            }
        }
        Err(io_err(
            &final_path,
            last_err.unwrap_or_else(|| std::io::Error::other("could not commit the output")),
        ))
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.tmp_path);
            if let Ok(mut l) = LIVE_TEMPORARIES.lock() {
                l.retain(|p| p != &self.tmp_path);
            }
        }
    }
}
