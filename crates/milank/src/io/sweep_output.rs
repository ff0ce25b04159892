//! The directory of a sweep (`milank sweep --out DIR`): written in place, point by point,
//! so that a killed sweep resumes where it stopped.
//!
//! # Files
//! - `.milank-sweep`: the sweep's identity (hash of the sweep and base case files and the
//!   milank version, the shard, the number of points, the CSV header), written first. A
//!   rerun into `DIR` resumes only when the identity is the same; a changed sweep file is
//!   refused. The file is locked while a sweep writes `DIR`, so two processes never write one
//!   journal.
//! - `points.journal`: one CSV row per finished point, in the order they finished, each
//!   appended with one `write` and flushed to disk (`fsync`) before the next point is
//!   reported. On resume a last line without its newline (a kill during the write) is cut
//!   off; every complete line is a finished point.
//! - `points.csv`: the header and the rows in canonical order (by point index), written from
//!   the journal when the sweep ends (temporary file, then rename): the same bytes whatever
//!   the order points finished in, the number of threads, or the interruptions.
//! - `sweep.json`, figures and the copies of the input files: written at the end (and
//!   `sweep.json` with `"complete": false` at the start).
//!
//! [`merge`] joins the directories of the shards of one sweep into one directory whose
//! `points.csv` is that of an unsharded run, byte for byte.

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::analysis::sweep::Shard;
use crate::error::{Error, Result};

use super::MARKER;

/// The identity file of a sweep directory.
pub const IDENTITY: &str = super::output_dir::SWEEP_IDENTITY;
/// The journal of finished points.
pub const JOURNAL: &str = "points.journal";
/// The points table.
pub const POINTS: &str = "points.csv";

fn io_err(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

fn usage(dir: &Path, m: impl Into<String>) -> Error {
    Error::Usage(format!("{}: {}", dir.display(), m.into()))
}

/// What makes two sweep directories the same sweep.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepIdentity {
    /// SHA-256 of the sweep file, the base case file and the milank version.
    pub hash: String,
    /// The slice of the points.
    pub shard: Shard,
    /// Points in the whole sweep.
    pub n_points: usize,
    /// The CSV header line (without newline).
    pub header: String,
}

impl SweepIdentity {
    /// The text of the identity file.
    pub fn to_text(&self) -> String {
        format!(
            "milank-sweep 1\nhash {}\nshard {}/{} batch {}\npoints {}\nheader {}\n",
            self.hash,
            self.shard.index,
            self.shard.count,
            self.shard.batch,
            self.n_points,
            self.header
        )
    }

    fn parse(text: &str) -> Option<SweepIdentity> {
        let mut lines = text.lines();
        if lines.next()? != "milank-sweep 1" {
            return None;
        }
        let hash = lines.next()?.strip_prefix("hash ")?.to_string();
        let (shard, batch) = lines
            .next()?
            .strip_prefix("shard ")?
            .split_once(" batch ")?;
        let (i, n) = shard.split_once('/')?;
        let shard = Shard::new(i.parse().ok()?, n.parse().ok()?)
            .ok()?
            .with_batch(batch.parse().ok()?);
        let n_points = lines.next()?.strip_prefix("points ")?.parse().ok()?;
        let header = lines.next()?.strip_prefix("header ")?.to_string();
        Some(SweepIdentity {
            hash,
            shard,
            n_points,
            header,
        })
    }

    /// Reads the identity of a sweep directory.
    pub fn read(dir: &Path) -> Result<SweepIdentity> {
        let p = dir.join(IDENTITY);
        let text = fs::read_to_string(&p).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => usage(dir, "not a sweep directory (no .milank-sweep)"),
            _ => io_err(&p, e),
        })?;
        SweepIdentity::parse(&text).ok_or_else(|| usage(dir, "unreadable .milank-sweep"))
    }
}

/// An open sweep directory: the finished points and the journal to append to.
pub struct SweepDir {
    dir: PathBuf,
    identity: SweepIdentity,
    journal: Mutex<File>,
    /// Held (locked) while the sweep writes.
    _lock: File,
    /// Finished rows by point index (from the journal when resuming).
    resumed: BTreeMap<usize, String>,
}

impl SweepDir {
    /// Opens `dir` for the sweep `identity`: creates it, or resumes the same sweep there. A
    /// directory holding anything else, or another sweep, is refused (with `restart`, a
    /// directory of another sweep is emptied of the files a sweep writes and started anew).
    pub fn open(dir: &Path, identity: &SweepIdentity, restart: bool) -> Result<SweepDir> {
        refuse_foreign_dir(dir)?;
        fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
        let id_path = dir.join(IDENTITY);
        let fresh = !id_path.exists();
        if fresh {
            write_synced(&dir.join(MARKER), b"")?;
            write_synced(&id_path, identity.to_text().as_bytes())?;
        }
        // The lock first: nothing of a sweep that is running is read as stale or removed.
        let lock = lock_identity(dir, &id_path)?;
        if !fresh {
            // An identity this version cannot read (another milank version's) is another
            // sweep.
            let old = SweepIdentity::read(dir).ok();
            if old.as_ref() != Some(identity) {
                if !restart {
                    return Err(another_sweep(dir, old.as_ref(), identity));
                }
                for f in [JOURNAL, POINTS, "sweep.json"] {
                    let _ = fs::remove_file(dir.join(f));
                }
                // In place (File::create truncates the locked file, same inode).
                write_synced(&id_path, identity.to_text().as_bytes())?;
            }
        }
        let jpath = dir.join(JOURNAL);
        let mut journal = OpenOptions::new()
            .read(true)
            .append(true)
            .create(true)
            .open(&jpath)
            .map_err(|e| io_err(&jpath, e))?;
        let resumed = read_journal(&mut journal, &jpath, identity)?;
        Ok(SweepDir {
            dir: dir.to_path_buf(),
            identity: identity.clone(),
            journal: Mutex::new(journal),
            _lock: lock,
            resumed,
        })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Rows finished before this run (by point index).
    pub fn resumed(&self) -> &BTreeMap<usize, String> {
        &self.resumed
    }

    /// Appends the row of a finished point (one line, no newline) and flushes it to disk.
    pub fn append(&self, row: &str) -> Result<()> {
        let path = self.dir.join(JOURNAL);
        let mut line = String::with_capacity(row.len() + 1);
        line.push_str(row);
        line.push('\n');
        let mut j = self.journal.lock().unwrap_or_else(|p| p.into_inner());
        j.write_all(line.as_bytes()).map_err(|e| io_err(&path, e))?;
        j.sync_data().map_err(|e| io_err(&path, e))
    }

    /// Writes `points.csv` from the journal: the header and every row in point order.
    /// Errors if a point of the shard is missing.
    pub fn write_points(&self) -> Result<usize> {
        let path = self.dir.join(JOURNAL);
        let mut j = self.journal.lock().unwrap_or_else(|p| p.into_inner());
        let rows = read_journal(&mut j, &path, &self.identity)?;
        let want = self.identity.shard.points(self.identity.n_points);
        if rows.len() != want.len() {
            return Err(usage(
                &self.dir,
                format!("{} of {} points are finished", rows.len(), want.len()),
            ));
        }
        let mut text =
            String::with_capacity(rows.values().map(|r| r.len() + 1).sum::<usize>() + 256);
        text.push_str(&self.identity.header);
        text.push('\n');
        for r in rows.values() {
            text.push_str(r);
            text.push('\n');
        }
        self.write_file(POINTS, text.as_bytes())?;
        Ok(rows.len())
    }

    /// Writes a file of the directory (temporary file, then rename).
    pub fn write_file(&self, name: &str, bytes: &[u8]) -> Result<()> {
        write_replacing(&self.dir, name, bytes)
    }
}

/// Writes `dir/name` through a temporary file renamed over it.
fn write_replacing(dir: &Path, name: &str, bytes: &[u8]) -> Result<()> {
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    write_synced(&tmp, bytes)?;
    let dest = dir.join(name);
    fs::rename(&tmp, &dest).map_err(|e| io_err(&dest, e))?;
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Refuses a path that is not a directory, a directory of the user's (not empty and no
/// identity file), and a sweep file that is a symbolic link (never written through).
fn refuse_foreign_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(usage(dir, "exists and is not a directory"));
    }
    // Never write or truncate through a link (it may point outside DIR).
    for name in [MARKER, IDENTITY, JOURNAL, POINTS] {
        let is_link = fs::symlink_metadata(dir.join(name)).is_ok_and(|m| m.is_symlink());
        if is_link {
            return Err(usage(
                dir,
                format!(
                    "{name} is a symbolic link; a sweep never writes through a link \
                     (remove it, or choose another --out)"
                ),
            ));
        }
    }
    if dir.exists() && !dir.join(IDENTITY).exists() {
        let empty = fs::read_dir(dir)
            .map_err(|e| io_err(dir, e))?
            .next()
            .is_none();
        if !empty {
            return Err(usage(
                dir,
                "exists and is not a sweep directory (no .milank-sweep): choose another --out",
            ));
        }
    }
    Ok(())
}

/// Takes the sweep's lock (on its identity file), or refuses while another run holds it.
fn lock_identity(dir: &Path, id_path: &Path) -> Result<File> {
    let lock = File::open(id_path).map_err(|e| io_err(id_path, e))?;
    match lock.try_lock() {
        Ok(()) => Ok(lock),
        Err(fs::TryLockError::WouldBlock) => {
            Err(usage(dir, "another milank sweep is writing this directory"))
        }
        Err(fs::TryLockError::Error(e)) => Err(io_err(id_path, e)),
    }
}

/// Why `dir` holds another sweep than `identity`.
fn another_sweep(dir: &Path, old: Option<&SweepIdentity>, identity: &SweepIdentity) -> Error {
    let what = match old {
        Some(old) if old.hash != identity.hash => {
            "the sweep file, the base case or the milank version changed"
        }
        Some(old) if old.shard != identity.shard => "it was run with another --shard",
        Some(_) => "its columns differ",
        None => "written by another milank version",
    };
    usage(
        dir,
        format!(
            "holds another sweep ({what}); choose another --out, or --restart to discard its \
             points"
        ),
    )
}

fn write_synced(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = File::create(path).map_err(|e| io_err(path, e))?;
    f.write_all(bytes).map_err(|e| io_err(path, e))?;
    f.sync_all().map_err(|e| io_err(path, e))
}

/// The complete rows of a journal by point index; cuts off a last partial line.
fn read_journal(
    f: &mut File,
    path: &Path,
    identity: &SweepIdentity,
) -> Result<BTreeMap<usize, String>> {
    let mut text = String::new();
    f.seek(SeekFrom::Start(0)).map_err(|e| io_err(path, e))?;
    let max = super::MAX_TABLE_BYTES;
    (&mut *f)
        .take(max + 1)
        .read_to_string(&mut text)
        .map_err(|e| io_err(path, e))?;
    if text.len() as u64 > max {
        return Err(Error::Usage(format!(
            "{}: larger than {} MiB, more than a sweep journal can be; remove the directory \
             to start over",
            path.display(),
            max >> 20
        )));
    }
    let complete = text.rfind('\n').map_or(0, |k| k + 1);
    if complete < text.len() {
        f.set_len(complete as u64).map_err(|e| io_err(path, e))?;
    }
    let mut rows = BTreeMap::new();
    for (lineno, line) in text[..complete].lines().enumerate() {
        add_row(&mut rows, line, identity).map_err(|m| {
            Error::Usage(format!(
                "{}: line {}: {m}; remove the directory to start over",
                path.display(),
                lineno + 1
            ))
        })?;
    }
    Ok(rows)
}

/// Adds one row of a journal or a shard's `points.csv` to `rows` by its point index,
/// checked: an index of this sweep and shard, listed once, with as many fields as the header.
fn add_row(
    rows: &mut BTreeMap<usize, String>,
    line: &str,
    identity: &SweepIdentity,
) -> std::result::Result<(), &'static str> {
    let idx: usize = line
        .split(',')
        .next()
        .and_then(|s| s.parse().ok())
        .ok_or("no point index")?;
    if idx >= identity.n_points || !identity.shard.contains(idx) {
        return Err("a point that is not in this sweep or shard");
    }
    if csv_fields(line) != identity.header.split(',').count() {
        return Err("a row with the wrong number of fields");
    }
    if rows.insert(idx, line.to_string()).is_some() {
        return Err("a point listed twice");
    }
    Ok(())
}

/// Number of fields of a CSV line (quotes respected).
fn csv_fields(line: &str) -> usize {
    let mut n = 1;
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => n += 1,
            _ => {}
        }
    }
    n
}

/// Adds the rows of shard directory `dir`'s `points.csv` (at most
/// [`super::MAX_TABLE_BYTES`]) to `rows`, checked: the sweep's header, a file that ends
/// with its last row's newline (not cut short), and every point of the shard exactly once,
/// each row with the header's number of fields.
fn shard_rows(dir: &Path, id: &SweepIdentity, rows: &mut BTreeMap<usize, String>) -> Result<()> {
    let p = dir.join(POINTS);
    if !p.exists() {
        return Err(usage(
            dir,
            "has no points.csv: the shard has not finished (rerun it to resume)",
        ));
    }
    let text = super::read_text(&p, "shard's points.csv", super::MAX_TABLE_BYTES)?;
    let mut lines = text.lines();
    if lines.next() != Some(id.header.as_str()) {
        return Err(usage(
            dir,
            "points.csv has another header than .milank-sweep",
        ));
    }
    if !text.ends_with('\n') {
        return Err(usage(
            dir,
            "points.csv ends in the middle of a row (cut short): rerun the shard",
        ));
    }
    let mut own = BTreeMap::new();
    for (k, line) in lines.enumerate() {
        add_row(&mut own, line, id)
            .map_err(|m| usage(dir, format!("points.csv line {}: {m}", k + 2)))?;
    }
    let want = id.shard.points(id.n_points);
    if own.len() != want.len() {
        let missing: Vec<String> = want
            .iter()
            .filter(|i| !own.contains_key(i))
            .take(5)
            .map(|i| i.to_string())
            .collect();
        return Err(usage(
            dir,
            format!(
                "points.csv has {} of the shard's {} points (missing: {}{})",
                own.len(),
                want.len(),
                missing.join(", "),
                if want.len() - own.len() > 5 {
                    ", ..."
                } else {
                    ""
                }
            ),
        ));
    }
    rows.append(&mut own);
    Ok(())
}

/// The shards of one sweep, checked and joined: the identity of the whole sweep and its
/// `points.csv` text.
pub struct Merged {
    /// The sweep (shard 1/1).
    pub identity: SweepIdentity,
    /// `points.csv` of the whole sweep.
    pub points_csv: String,
    /// The shard directories, by shard index.
    pub shards: Vec<PathBuf>,
}

/// Joins the shard directories of one sweep. Refuses directories of different sweeps,
/// shards given twice or missing, and shards whose points are not all finished.
pub fn merge(dirs: &[PathBuf]) -> Result<Merged> {
    if dirs.is_empty() {
        return Err(Error::Argument("merge: give the shard directories".into()));
    }
    let mut by_shard: BTreeMap<usize, (PathBuf, SweepIdentity)> = BTreeMap::new();
    let mut first: Option<SweepIdentity> = None;
    for d in dirs {
        let id = SweepIdentity::read(d)?;
        if let Some(f) = &first {
            if id.hash != f.hash || id.header != f.header || id.n_points != f.n_points {
                return Err(usage(
                    d,
                    "is a shard of another sweep than the first directory",
                ));
            }
            if id.shard.count != f.shard.count {
                return Err(usage(
                    d,
                    format!(
                        "is shard {}/{}, the first directory was split into {}",
                        id.shard.index, id.shard.count, f.shard.count
                    ),
                ));
            }
        } else {
            first = Some(id.clone());
        }
        if let Some((other, _)) = by_shard.insert(id.shard.index, (d.clone(), id.clone())) {
            return Err(usage(
                d,
                format!("shard {} is also in {}", id.shard.index, other.display()),
            ));
        }
    }
    let first = first.unwrap_or_else(|| unreachable!("dirs is not empty"));
    let count = first.shard.count;
    let missing: Vec<String> = (1..=count)
        .filter(|i| !by_shard.contains_key(i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(Error::Usage(format!(
            "merge: shard(s) {} missing",
            missing.join(", ")
        )));
    }
    let mut rows: BTreeMap<usize, String> = BTreeMap::new();
    for (dir, id) in by_shard.values() {
        shard_rows(dir, id, &mut rows)?;
    }
    let mut points_csv = String::new();
    points_csv.push_str(&first.header);
    points_csv.push('\n');
    for r in rows.values() {
        points_csv.push_str(r);
        points_csv.push('\n');
    }
    Ok(Merged {
        identity: SweepIdentity {
            shard: Shard::ALL.with_batch(first.shard.batch),
            ..first
        },
        points_csv,
        shards: by_shard.into_values().map(|(d, _)| d).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ident(shard: Shard) -> SweepIdentity {
        SweepIdentity {
            hash: "abc".into(),
            shard,
            n_points: 5,
            header: "point,x,y".into(),
        }
    }

    #[test]
    fn a_partial_last_line_is_cut_and_the_rest_resumes() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("s");
        let id = ident(Shard::ALL);
        {
            let s = SweepDir::open(&dir, &id, false).unwrap();
            s.append("3,1,2").unwrap();
            s.append("0,1,\"a,b\"").unwrap();
        }
        // A kill in the middle of a write.
        let mut f = OpenOptions::new()
            .append(true)
            .open(dir.join(JOURNAL))
            .unwrap();
        f.write_all(b"4,1").unwrap();
        drop(f);
        let s = SweepDir::open(&dir, &id, false).unwrap();
        assert_eq!(s.resumed().keys().copied().collect::<Vec<_>>(), vec![0, 3]);
        assert_eq!(
            fs::read_to_string(dir.join(JOURNAL)).unwrap(),
            "3,1,2\n0,1,\"a,b\"\n"
        );
        for r in ["1,0,0", "2,0,0", "4,0,0"] {
            s.append(r).unwrap();
        }
        s.write_points().unwrap();
        assert_eq!(
            fs::read_to_string(dir.join(POINTS)).unwrap(),
            "point,x,y\n0,1,\"a,b\"\n1,0,0\n2,0,0\n3,1,2\n4,0,0\n"
        );
    }

    #[test]
    fn another_sweep_or_a_user_directory_is_refused() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("s");
        drop(SweepDir::open(&dir, &ident(Shard::ALL), false).unwrap());
        let mut other = ident(Shard::ALL);
        other.hash = "def".into();
        let e = SweepDir::open(&dir, &other, false).err().unwrap();
        assert!(e.to_string().contains("changed"), "{e}");
        let e = SweepDir::open(&dir, &ident(Shard::new(1, 2).unwrap()), false)
            .err()
            .unwrap();
        assert!(e.to_string().contains("--shard"), "{e}");
        // A directory of the user's.
        let user = d.path().join("mine");
        fs::create_dir(&user).unwrap();
        fs::write(user.join("notes.txt"), "x").unwrap();
        assert!(SweepDir::open(&user, &ident(Shard::ALL), true).is_err());
        assert_eq!(fs::read_to_string(user.join("notes.txt")).unwrap(), "x");
    }

    #[test]
    fn a_second_writer_is_refused_while_the_first_holds_the_directory() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("s");
        let a = SweepDir::open(&dir, &ident(Shard::ALL), false).unwrap();
        assert!(SweepDir::open(&dir, &ident(Shard::ALL), false).is_err());
        drop(a);
        assert!(SweepDir::open(&dir, &ident(Shard::ALL), false).is_ok());
    }

    #[test]
    fn restart_never_discards_the_points_of_a_sweep_that_is_running() {
        // A sweep of another identity is writing the directory; `--restart` must not empty
        // its journal under it (the lock is taken before anything is removed).
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("s");
        let running = SweepDir::open(&dir, &ident(Shard::ALL), false).unwrap();
        running.append("0,1,2").unwrap();
        let mut other = ident(Shard::ALL);
        other.hash = "def".into();
        let e = SweepDir::open(&dir, &other, true).err().unwrap();
        assert!(e.to_string().contains("another milank sweep"), "{e}");
        assert_eq!(fs::read_to_string(dir.join(JOURNAL)).unwrap(), "0,1,2\n");
        assert_eq!(SweepIdentity::read(&dir).unwrap(), ident(Shard::ALL));
        drop(running);
        // Once it has stopped, --restart replaces it.
        let s = SweepDir::open(&dir, &other, true).unwrap();
        assert!(s.resumed().is_empty());
        assert_eq!(SweepIdentity::read(&dir).unwrap(), other);
    }

    #[test]
    fn merge_joins_shards_and_refuses_gaps_and_mixtures() {
        let d = tempfile::tempdir().unwrap();
        let mut dirs = Vec::new();
        for i in 1..=2 {
            let dir = d.path().join(format!("s{i}"));
            let s = SweepDir::open(&dir, &ident(Shard::new(i, 2).unwrap()), false).unwrap();
            for p in Shard::new(i, 2).unwrap().points(5).into_iter().rev() {
                s.append(&format!("{p},{p},0")).unwrap();
            }
            s.write_points().unwrap();
            dirs.push(dir);
        }
        let m = merge(&dirs).unwrap();
        assert_eq!(
            m.points_csv,
            "point,x,y\n0,0,0\n1,1,0\n2,2,0\n3,3,0\n4,4,0\n"
        );
        let e = merge(&dirs[..1]).err().unwrap();
        assert!(e.to_string().contains("2/2 missing"), "{e}");
        let e = merge(&[dirs[0].clone(), dirs[0].clone()]).err().unwrap();
        assert!(e.to_string().contains("also in"), "{e}");
    }
}
