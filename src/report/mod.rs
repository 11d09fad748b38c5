//! Output files: atomic writing, CSV time series and JSON documents shared by the commands.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// Version of every JSON document this tool writes; bumped when a field changes meaning or is removed.
pub const SCHEMA_VERSION: u32 = 1;
/// The crate version, echoed in every output.
pub const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Why a report could not be produced.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The request is invalid (a sweep specification, a case label, an invalid swept value).
    #[error("{0}")]
    Input(String),
    /// A runtime failure: a file could not be written, a simulation failed.
    #[error("{0}")]
    Runtime(String),
}

/// Held while an output set or file is being written ([`publish_set`], [`write_atomic`]).
static OUTPUT_LOCK: Mutex<()> = Mutex::new(());

/// Take the output lock: while it is held no output set or file is being written, and none starts.
/// An interrupt handler takes it before ending the process, so an interrupt during a write waits for
/// the set to be complete, and an interrupt before it leaves nothing (no staging directory, no
/// temporary file).
pub fn hold_outputs() -> MutexGuard<'static, ()> {
    OUTPUT_LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// Write `text` to standard output and flush it. A stdout that cannot be written (a closed pipe as
/// in `hoistopt schema | head -c 1`, a full disk) is a runtime failure (exit 3), never a panic.
pub fn out_text(text: &str) -> Result<(), ReportError> {
    let mut o = io::stdout().lock();
    o.write_all(text.as_bytes())
        .and_then(|_| o.flush())
        .map_err(|e| ReportError::Runtime(format!("cannot write to standard output: {e}")))
}

/// [`out_text`] with a line end.
pub fn out_line(text: &str) -> Result<(), ReportError> {
    out_text(&format!("{text}\n"))
}

/// Write one line of diagnostics (a warning, an error, progress) to standard error. A stderr that
/// cannot be written (closed, full) loses the line and nothing else: the run goes on, and signals and
/// exit codes work as documented.
pub fn note(text: &str) {
    let mut e = io::stderr().lock();
    let _ = e.write_all(format!("{text}\n").as_bytes());
    let _ = e.flush();
}

/// Create an output directory (and its parents); the error names the directory.
pub fn create_dir(out: &Path) -> Result<(), ReportError> {
    fs::create_dir_all(out)
        .map_err(|e| ReportError::Runtime(format!("cannot create {}: {e}", out.display())))
}

/// [`write_atomic`] a text file; the error names the file.
pub fn write_file(path: &Path, text: &str) -> Result<(), ReportError> {
    write_atomic(path, text.as_bytes())
        .map_err(|e| ReportError::Runtime(format!("cannot write {}: {e}", path.display())))
}

/// Name of the manifest every output set carries in its directory: the files of the set, each with
/// its size \[bytes\] and FNV-1a 64-bit digest. A file of the directory is the tool's only if the
/// manifest names it; every other entry is the user's and is never moved, replaced or deleted.
pub const MANIFEST: &str = ".hoistopt-manifest";

/// First line of a manifest whose set is whole (every listed file is the one written).
const MANIFEST_COMPLETE: &str = "hoistopt output set 1: complete";
/// First line of a manifest written while a set replaces another in place: the names are claimed,
/// but the files may still be a mixture of the two sets.
const MANIFEST_WRITING: &str = "hoistopt output set 1: writing";

/// How long a run waits for another run publishing into the same parent directory \[s\].
pub const PUBLISH_LOCK_WAIT_S: f64 = 30.0;

/// FNV-1a 64-bit digest of `bytes` (offset basis 0xcbf29ce484222325, prime 0x100000001b3; Fowler,
/// Noll, Vo, <http://www.isthe.com/chongo/tech/comp/fnv/>): detects a changed byte, a reordered or
/// mixed file; it is no protection against a deliberate forgery.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The text of a manifest listing `files` (by name, so the same set gives the same manifest).
fn manifest_text(first_line: &str, files: &[(String, String)]) -> String {
    let mut s = format!("{first_line}\n");
    let mut sorted: Vec<&(String, String)> = files.iter().collect();
    sorted.sort_by(|a, b| a.0.cmp(&b.0));
    for (name, text) in sorted {
        s.push_str(&format!(
            "fnv1a64 {:016x} {} {name}\n",
            fnv1a64(text.as_bytes()),
            text.len()
        ));
    }
    s
}

/// A plain file name (no directory part, not `.`/`..`, not the manifest itself).
fn plain_name(n: &str) -> bool {
    !n.is_empty() && n != "." && n != ".." && n != MANIFEST && !n.contains(['/', '\0'])
}

/// The names a manifest claims (empty when there is none; lines that do not parse claim nothing).
fn manifest_names(dir: &Path) -> Vec<String> {
    let Ok(text) = fs::read_to_string(dir.join(MANIFEST)) else {
        return Vec::new();
    };
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let mut it = l.splitn(4, ' ');
            let (Some("fnv1a64"), Some(_), Some(_), Some(name)) =
                (it.next(), it.next(), it.next(), it.next())
            else {
                return None;
            };
            plain_name(name).then(|| name.to_string())
        })
        .collect()
}

/// Whether the process `pid` is gone (`/proc/<pid>` absent while `/proc/self` exists). Unknown
/// (no `/proc`): not gone, so nothing is removed.
fn process_gone(pid: u32) -> bool {
    Path::new("/proc/self").exists() && !Path::new(&format!("/proc/{pid}")).exists()
}

/// The pid of a leftover entry `.<stem>.<tag>-<pid>`, if `entry` is one.
fn leftover_pid(entry: &str, stem: &str, tags: &[&str]) -> Option<u32> {
    let rest = entry
        .strip_prefix('.')?
        .strip_prefix(stem)?
        .strip_prefix('.')?;
    tags.iter()
        .find_map(|t| rest.strip_prefix(t)?.strip_prefix('-')?.parse::<u32>().ok())
}

/// Remove the staging and set-aside directories beside `out` (named `.<name>.staging-<pid>`,
/// `.<name>.old-<pid>`) and the temporary files inside it (`.<file>.tmp-<pid>`) that a killed run
/// left: only those of processes that no longer exist.
fn remove_leftovers(parent: &Path, name: &str, out: &Path) {
    let me = std::process::id();
    if let Ok(entries) = fs::read_dir(parent) {
        for e in entries.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if let Some(pid) = leftover_pid(&n, name, &["staging", "old"]) {
                if pid != me && process_gone(pid) {
                    let _ = fs::remove_dir_all(e.path());
                }
            }
        }
    }
    if let Ok(entries) = fs::read_dir(out) {
        for e in entries.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            let Some(stem) = n.strip_prefix('.').and_then(|r| r.rsplit_once(".tmp-")) else {
                continue;
            };
            if let Ok(pid) = stem.1.parse::<u32>() {
                if pid != me && process_gone(pid) {
                    let _ = fs::remove_file(e.path());
                }
            }
        }
    }
}

/// Take the publishing lock of `dir` (an advisory `flock` on the directory itself), waiting up to
/// [`PUBLISH_LOCK_WAIT_S`] for another run that holds it. `None`: the directory cannot be opened
/// (no lock is possible, the set is written without one).
fn lock_dir(dir: &Path, out: &Path) -> Result<Option<fs::File>, ReportError> {
    let Ok(f) = fs::File::open(dir) else {
        return Ok(None);
    };
    let start = std::time::Instant::now();
    loop {
        match f.try_lock() {
            Ok(()) => return Ok(Some(f)),
            Err(fs::TryLockError::WouldBlock) => {
                if start.elapsed().as_secs_f64() > PUBLISH_LOCK_WAIT_S {
                    return Err(ReportError::Runtime(format!(
                        "cannot write the output set to {}: another run has been writing an output \
                         set into {} for over {PUBLISH_LOCK_WAIT_S} s; try again when it ends",
                        out.display(),
                        dir.display()
                    )));
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            // A file system without locks: write without one.
            Err(fs::TryLockError::Error(_)) => return Ok(None),
        }
    }
}

/// Write `text` to `path` and flush it to disk.
fn write_synced(path: &Path, text: &str) -> io::Result<()> {
    let mut f = fs::File::create(path)?;
    f.write_all(text.as_bytes())?;
    f.sync_all()
}

/// Write a whole output set into the directory `out`, replacing the set an earlier run wrote there.
///
/// Ownership: the set's directory holds a manifest ([`MANIFEST`]) naming the set's files with their
/// sizes and digests. A file is the tool's only if the manifest of the directory names it; nothing
/// else in the directory is ever moved, replaced or deleted. A file of the new set whose name is
/// taken by an entry no manifest claims is refused before anything is touched.
///
/// Where: `out` is the directory itself: a symbolic link is followed (the files go into its target,
/// the link stays), `DIR/.` is `DIR`. `out` and its parents are created when missing.
///
/// How, and what a reader sees:
/// - `out` missing, or holding nothing but the earlier set: the set is written (and flushed) into a
///   fresh hidden staging directory beside `out`, which is then renamed into place (the earlier set
///   is moved aside first and its files deleted). A reader of `out` sees the earlier set, no
///   directory for an instant, or the new set, each whole.
/// - `out` holding files of the user's, or not renamable (a mount point, `out` owned by another
///   user in a sticky directory such as `/tmp`): every file is written (and flushed) as a temporary
///   file inside `out` first; then the manifest claims the old and new names (first line
///   `... writing`), each file is renamed over its name, the manifest is rewritten for the new set
///   (`... complete`) and the earlier set's files the new one does not have are deleted. Every file
///   is whole at every instant (the earlier one or the new one); while the renames run a reader can
///   see a mixture of the two sets, which the manifest shows: its first line is not `... complete`,
///   or a file's digest differs from the one it lists.
///
/// A failure before the renames (disk full, no permission) leaves `out` as it was, with no staging
/// directory or temporary file. Runs publishing into the same parent directory take turns (a lock
/// on the directory, waited for up to [`PUBLISH_LOCK_WAIT_S`]). Staging directories and temporary
/// files of killed runs (their process gone) are removed.
pub fn publish_set(out: &Path, files: &[(String, String)]) -> Result<(), ReportError> {
    let runtime = |what: &str, p: &Path, e: io::Error| {
        ReportError::Runtime(format!("cannot {what} {}: {e}", p.display()))
    };
    if let Some((n, _)) = files.iter().find(|(n, _)| !plain_name(n)) {
        return Err(ReportError::Runtime(format!(
            "cannot write the output set to {}: \"{n}\" is not a plain file name",
            out.display()
        )));
    }
    let not_dir = |p: &Path| {
        ReportError::Runtime(format!(
            "cannot write the output set to {}: it exists and is not a directory",
            p.display()
        ))
    };
    // The directory itself: links followed, `.` and `..` resolved. A missing `out` whose last
    // component is `.` or `..` is created first.
    let ends_in_name = matches!(
        out.components().next_back(),
        Some(std::path::Component::Normal(_))
    );
    if !ends_in_name && fs::symlink_metadata(out).is_err() {
        fs::create_dir_all(out).map_err(|e| runtime("create", out, e))?;
    }
    let out_abs = match fs::metadata(out) {
        Ok(m) if m.is_dir() => out.canonicalize().map_err(|e| runtime("resolve", out, e))?,
        Ok(_) => return Err(not_dir(out)),
        Err(_) if fs::symlink_metadata(out).is_ok() => {
            return Err(ReportError::Runtime(format!(
                "cannot write the output set to {}: it is a symbolic link to a missing directory",
                out.display()
            )))
        }
        Err(_) => std::path::absolute(out).map_err(|e| runtime("resolve", out, e))?,
    };
    let (Some(parent), Some(name)) = (out_abs.parent(), out_abs.file_name()) else {
        return Err(ReportError::Runtime(format!(
            "cannot write the output set to {}: the root directory cannot hold one",
            out.display()
        )));
    };
    let parent = parent.to_path_buf();
    let name = name.to_string_lossy().into_owned();
    fs::create_dir_all(&parent).map_err(|e| runtime("create", &parent, e))?;
    // Turns with other runs: the parent's lock (the directory itself when the parent cannot be
    // opened). Taken before the output lock, so that an interrupt never waits for another run.
    let _turn = match lock_dir(&parent, &out_abs)? {
        Some(l) => Some(l),
        None => lock_dir(&out_abs, &out_abs)?,
    };
    let _writing = hold_outputs();
    remove_leftovers(&parent, &name, &out_abs);
    let exists = match fs::symlink_metadata(&out_abs) {
        Ok(m) if m.is_dir() => true,
        Ok(_) => return Err(not_dir(&out_abs)),
        Err(_) => false,
    };
    let ours = manifest_names(&out_abs);
    let is_ours = |n: &str| n == MANIFEST || ours.iter().any(|o| o == n);
    let mut theirs = Vec::new();
    if exists {
        let entries = fs::read_dir(&out_abs).map_err(|e| runtime("read", &out_abs, e))?;
        for e in entries {
            let e = e.map_err(|e| runtime("read", &out_abs, e))?;
            theirs.push(e.file_name().to_string_lossy().into_owned());
        }
        theirs.retain(|n| !is_ours(n));
        theirs.sort();
        if let Some(n) = files.iter().map(|(n, _)| n).find(|n| theirs.contains(n)) {
            return Err(ReportError::Runtime(format!(
                "cannot write the output set to {}: {} exists and is not a file of a set this tool \
                 wrote there (its {MANIFEST} does not list it); move it away or choose another \
                 output directory",
                out_abs.display(),
                out_abs.join(n).display()
            )));
        }
    }
    let pid = std::process::id();
    // A directory this tool made (it has a manifest) is replaced whole; one the user made, or one
    // holding the user's files, is written in place.
    let ours_alone = !exists || (theirs.is_empty() && out_abs.join(MANIFEST).is_file());
    if ours_alone {
        match publish_by_rename(&parent, &name, &out_abs, exists, &ours, files, pid)? {
            Renamed::Done => return Ok(()),
            Renamed::NotRenamable => {}
        }
    }
    publish_in_place(&out_abs, &ours, files, pid)
}

/// Outcome of [`publish_by_rename`].
enum Renamed {
    /// The set is in place.
    Done,
    /// `out` (or its replacement) cannot be renamed; nothing was changed.
    NotRenamable,
}

/// The staging-directory way of [`publish_set`] (`out` missing or holding only the earlier set).
fn publish_by_rename(
    parent: &Path,
    name: &str,
    out: &Path,
    exists: bool,
    ours: &[String],
    files: &[(String, String)],
    pid: u32,
) -> Result<Renamed, ReportError> {
    let runtime = |what: &str, p: &Path, e: io::Error| {
        ReportError::Runtime(format!("cannot {what} {}: {e}", p.display()))
    };
    let staging = parent.join(format!(".{name}.staging-{pid}"));
    let old = parent.join(format!(".{name}.old-{pid}"));
    let _ = fs::remove_dir_all(&staging);
    if let Err(e) = fs::create_dir(&staging) {
        if exists {
            // The parent is not writable (a mount point's, a shared directory's): write in place.
            return Ok(Renamed::NotRenamable);
        }
        return Err(runtime("create", &staging, e));
    }
    let written = (|| {
        for (file, text) in files {
            write_synced(&staging.join(file), text)
                .map_err(|e| runtime("write", &out.join(file), e))?;
        }
        write_synced(
            &staging.join(MANIFEST),
            &manifest_text(MANIFEST_COMPLETE, files),
        )
        .map_err(|e| runtime("write", &out.join(MANIFEST), e))
    })();
    if let Err(e) = written {
        let _ = fs::remove_dir_all(&staging);
        return Err(e);
    }
    if exists {
        if fs::rename(out, &old).is_err() {
            let _ = fs::remove_dir_all(&staging);
            return Ok(Renamed::NotRenamable);
        }
        // A file the user made in `out` between the listing and the rename: put `out` back and
        // write in place.
        let intruder = fs::read_dir(&old).map_or(true, |it| {
            it.flatten().any(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                n != MANIFEST && !ours.contains(&n)
            })
        });
        if intruder {
            let _ = fs::remove_dir_all(&staging);
            fs::rename(&old, out).map_err(|e| runtime("restore", out, e))?;
            return Ok(Renamed::NotRenamable);
        }
    }
    if let Err(e) = fs::rename(&staging, out) {
        let _ = fs::remove_dir_all(&staging);
        if exists {
            fs::rename(&old, out).map_err(|e| runtime("restore", out, e))?;
            return Ok(Renamed::NotRenamable);
        }
        return Err(runtime("create", out, e));
    }
    if exists {
        // Only the earlier set's files (and its manifest), then the empty directory.
        for n in ours.iter().map(String::as_str).chain([MANIFEST]) {
            let _ = fs::remove_file(old.join(n));
        }
        let _ = fs::remove_dir(&old);
    }
    Ok(Renamed::Done)
}

/// The in-place way of [`publish_set`] (`out` holding files of the user's, or not renamable).
fn publish_in_place(
    out: &Path,
    ours: &[String],
    files: &[(String, String)],
    pid: u32,
) -> Result<(), ReportError> {
    let runtime = |what: &str, p: &Path, e: io::Error| {
        ReportError::Runtime(format!("cannot {what} {}: {e}", p.display()))
    };
    fs::create_dir_all(out).map_err(|e| runtime("create", out, e))?;
    let tmp = |n: &str| out.join(format!(".{n}.tmp-{pid}"));
    let mut made: Vec<PathBuf> = Vec::new();
    let cleanup = |made: &[PathBuf]| {
        for p in made {
            let _ = fs::remove_file(p);
        }
    };
    let claim: Vec<(String, String)> = ours
        .iter()
        .filter(|o| !files.iter().any(|(n, _)| n == *o))
        .map(|o| (o.clone(), String::new()))
        .chain(files.iter().cloned())
        .collect();
    let staged = (|| {
        for (file, text) in files {
            let p = tmp(file);
            made.push(p.clone());
            write_synced(&p, text).map_err(|e| runtime("write", &out.join(file), e))?;
        }
        for (m, first) in [("claim", MANIFEST_WRITING), ("final", MANIFEST_COMPLETE)] {
            let p = out.join(format!(".{MANIFEST}.{m}-{pid}"));
            made.push(p.clone());
            let list = if m == "claim" { &claim[..] } else { files };
            write_synced(&p, &manifest_text(first, list))
                .map_err(|e| runtime("write", &out.join(MANIFEST), e))?;
        }
        Ok(())
    })();
    if let Err(e) = staged {
        cleanup(&made);
        return Err(e);
    }
    // From here on only renames within `out` and deletions of the earlier set's files.
    let claim_path = out.join(format!(".{MANIFEST}.claim-{pid}"));
    let final_path = out.join(format!(".{MANIFEST}.final-{pid}"));
    if let Err(e) = fs::rename(&claim_path, out.join(MANIFEST)) {
        cleanup(&made);
        return Err(runtime("write", &out.join(MANIFEST), e));
    }
    for (file, _) in files {
        if let Err(e) = fs::rename(tmp(file), out.join(file)) {
            cleanup(&made);
            return Err(runtime("write", &out.join(file), e));
        }
    }
    fs::rename(&final_path, out.join(MANIFEST))
        .map_err(|e| runtime("write", &out.join(MANIFEST), e))?;
    for o in ours {
        if !files.iter().any(|(n, _)| n == o) {
            let _ = fs::remove_file(out.join(o));
        }
    }
    Ok(())
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, flushed to disk, then
/// renamed over the target. A crash leaves either the old file or the new one, never half of one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let _writing = hold_outputs();
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, "output path has no file name")
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_content_and_leaves_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        write_atomic(&p, b"first").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "second");
        let names: Vec<_> = fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "only the target file remains");
    }

    #[test]
    fn csv_rows_keep_at_least_the_csv_rate() {
        // On a uniform step h the rows are every k-th step with k h ≤ 1 / 32 Hz < (k + 1) h, and the
        // last (the old stride): 1.5 ms → k = 20 (30 ms, 33.3 Hz); an exact divisor of 1/32 s
        // (1/640 s) gives exactly 20 despite rounding; a step coarser than 1/32 s keeps every step;
        // the full rate is every step.
        assert_eq!(
            CSV_RATE_HZ, 32.0,
            "the strides below are worked out for 32 Hz"
        );
        let grid =
            |h: f64, steps: usize| -> Vec<f64> { (0..=steps).map(|k| k as f64 * h).collect() };
        let every = |k: usize, steps: usize| -> Vec<usize> {
            let mut v: Vec<usize> = (0..=steps).step_by(k).collect();
            if v.last() != Some(&steps) {
                v.push(steps);
            }
            v
        };
        assert_eq!(
            csv_row_indices(&grid(0.0015, 45), CsvRate::Decimated),
            every(20, 45)
        );
        assert_eq!(
            csv_row_indices(&grid(1.0 / 640.0, 45), CsvRate::Decimated),
            every(20, 45)
        );
        assert_eq!(
            csv_row_indices(&grid(0.04, 7), CsvRate::Decimated),
            every(1, 7)
        );
        assert_eq!(
            csv_row_indices(&grid(0.0015, 25), CsvRate::Full),
            every(1, 25)
        );
        // A step that changes (1 ms, then 4 ms): the stride follows the local step (31, then 29 to
        // reach the change at 60 ms, then 7), and the last sample ends the rows.
        let mut t: Vec<f64> = (0..=60).map(|k| k as f64 * 1e-3).collect();
        t.extend((1..=15).map(|k| 0.060 + k as f64 * 4e-3));
        let rows = csv_row_indices(&t, CsvRate::Decimated);
        assert_eq!(rows, vec![0, 31, 60, 67, 74, 75]);
        assert!(csv_row_indices(&[], CsvRate::Decimated).is_empty());
    }

    #[test]
    fn csv_decimals_follow_the_column_range() {
        // d = −⌊log10(S · 1e-4)⌋ for the range S, capped by the full-rate decimals: a 108 m span
        // range → 1.08e-2 → 2 decimals (1 cm); a traction ratio 1.1619 … 1.1627 (S = 8e-4) →
        // 8e-8 → 8 decimals, capped at 6 if the full rate has 6; a constant column uses its size
        // (113 m → 2); zeros print with none; no finite value keeps the full-rate decimals.
        assert_eq!(csv_decimals(&[5.0, 113.0, 60.0], 6), 2);
        assert_eq!(csv_decimals(&[1.1619, 1.1627], 9), 8);
        assert_eq!(csv_decimals(&[1.1619, 1.1627], 6), 6);
        assert_eq!(csv_decimals(&[113.0, 113.0], 6), 2);
        assert_eq!(csv_decimals(&[0.0, 0.0], 6), 0);
        assert_eq!(csv_decimals(&[f64::NAN], 6), 6);
        assert_eq!(csv_decimals(&[0.0, 5.0e4], 3), 0);
        // The resolution is at most 1e-4 of the range and more than 1e-5 of it, on any range that
        // needs decimals (below 1e5).
        for k in -12..=4 {
            for m in [1.1, 2.5, 9.9] {
                let s = m * 10f64.powi(k);
                let q = 10f64.powi(-(csv_decimals(&[0.0, s], 30) as i32));
                assert!(
                    q <= s * CSV_RESOLUTION_REL * (1.0 + 1e-12)
                        && q > s * CSV_RESOLUTION_REL / 10.0,
                    "range {s}: resolution {q}"
                );
            }
        }
    }

    #[test]
    fn trimmed_numbers_drop_only_trailing_zeros() {
        // The decimated CSV's number format: rounding to d decimals, then no trailing zeros, no
        // trailing point, no sign on a zero; integers and non-finite values are unchanged.
        let fmt = |v: f64, d: usize| {
            let mut o = String::new();
            push_trimmed(&mut o, v, d);
            o
        };
        assert_eq!(fmt(6.0, 4), "6");
        assert_eq!(fmt(2.5, 4), "2.5");
        assert_eq!(fmt(-0.00004, 4), "0");
        assert_eq!(fmt(-0.00016, 4), "-0.0002");
        assert_eq!(fmt(1200.0, 0), "1200");
        assert_eq!(fmt(10.04, 1), "10");
        assert_eq!(fmt(f64::NAN, 3), "NaN");
        // Parsed back, a trimmed number is the value to within half a unit of the last decimal.
        for (v, d) in [
            (0.123456, 3),
            (-57.64349, 2),
            (4865.21349, 1),
            (1.16230511, 6),
        ] {
            let back: f64 = fmt(v, d).parse().unwrap();
            assert!(
                (back - v).abs() <= 0.5 * 10f64.powi(-(d as i32)) * (1.0 + 1e-9),
                "{v} {d}"
            );
        }
    }
}

pub mod check;
pub mod design;
pub mod explain;
mod figures;
pub use crate::quantity as fmt;
pub mod html;
pub mod pareto;
pub mod plot;
mod results;
pub mod ride;
pub mod sensitivity;
pub mod shard;
pub mod sheet;
pub mod stops;
pub mod sweep;

use crate::motion::Profile;
use serde_json::json;
use std::fmt::Write as _;

/// Columns of the sampled motion profile (`hoistopt profile --csv`) with their CSV decimals.
pub const PROFILE_COLUMNS: [(&str, usize); 5] = [
    ("t_s", 6),
    ("travel_m", 9),
    ("velocity_mps", 9),
    ("accel_mps2", 9),
    ("jerk_mps3", 9),
];

/// The motion profile sampled every `dt` seconds (and at the end), in the order of
/// [`PROFILE_COLUMNS`]: time \[s\], travel \[m\], velocity [m/s], acceleration [m/s²], jerk [m/s³].
pub fn profile_samples(profile: &Profile, dt: f64) -> [Vec<f64>; 5] {
    let t_end = profile.flight_time();
    let n = (t_end / dt).ceil() as usize;
    let mut cols: [Vec<f64>; 5] = Default::default();
    for i in 0..=n {
        let t = (i as f64 * dt).min(t_end);
        let k = profile.state(t);
        for (c, x) in cols.iter_mut().zip([t, k.s, k.v, k.a, k.j]) {
            c.push(x);
        }
    }
    cols
}

/// The motion profile sampled every `dt` seconds (and at the end) as CSV with the columns of
/// [`PROFILE_COLUMNS`] along the travel.
pub fn profile_csv(profile: &Profile, dt: f64) -> String {
    let names: Vec<&str> = PROFILE_COLUMNS.iter().map(|c| c.0).collect();
    let mut o = names.join(",") + "\n";
    let cols = profile_samples(profile, dt);
    for i in 0..cols[0].len() {
        for (j, (c, (_, d))) in cols.iter().zip(PROFILE_COLUMNS).enumerate() {
            if j > 0 {
                o.push(',');
            }
            let _ = write!(o, "{:.*}", d, c[i]);
        }
        o.push('\n');
    }
    o
}

/// The summary `hoistopt profile --json` prints: flight time, peaks and the seven phases.
pub fn profile_summary(profile: &Profile, jerks: &crate::motion::Jerks) -> serde_json::Value {
    let phases: Vec<_> = profile
        .phases()
        .iter()
        .map(|p| json!({"start_s": p.start, "duration_s": p.duration, "jerk_mps3": p.jerk}))
        .collect();
    json!({
        "schema_version": SCHEMA_VERSION,
        "tool_version": TOOL_VERSION,
        "travel_m": profile.travel(),
        "jerks_mps3": jerks.0,
        "flight_time_s": profile.flight_time(),
        "peak_velocity_mps": profile.peak_velocity(),
        "peak_accel_mps2": profile.peak_acceleration(),
        "peak_decel_mps2": profile.peak_deceleration(),
        "phases": phases,
    })
}

/// `simulation.json`: the design, settings, safety, per-case results and constraints of a simulation,
/// the drive (`"rigid"` or `"coupled"`), the machine settings ([`machine_summary`]) and the Campbell
/// diagram of the case with the largest p-p vibration ([`campbell_json`]).
pub fn simulation_summary(
    problem: &crate::problem::Problem,
    design: &crate::problem::Design,
    settings: &crate::problem::ModelSettings,
    comfort: &crate::comfort::ComfortSettings,
    ev: &crate::assess::Evaluation,
    responses: &[crate::sim::Response],
    campbell: Option<&crate::sim::Campbell>,
) -> serde_json::Value {
    let doc = json!({
        "schema_version": SCHEMA_VERSION,
        "tool_version": TOOL_VERSION,
        "title": problem.title,
        "design": design,
        "model": settings,
        "rho_inf": crate::sim::DEFAULT_RHO_INF,
        "comfort_settings": comfort,
        "safety": ev.safety,
        "traction": ev.traction,
        "cases": ev.cases,
        "constraints": ev.constraints,
        "feasible": ev.feasible,
        "drive": responses.first().map_or(crate::sim::DriveModel::Rigid.kind(), |r| r.drive.kind()),
        "machine": machine_summary(problem, ev, responses),
        "campbell": crate::assess::campbell::governing_vibration_case(ev).and_then(|i| {
            let r = responses.get(i)?;
            Some(campbell_json(&ev.cases[i].label, r, campbell))
        }),
    });
    with_scenarios(doc, problem)
}

/// The `scenarios` list of `simulation.json` and `results.json` (with `[uncertainty]` only): per
/// scenario its id (the suffix of its case labels, `s1`, ...), label and values.
pub fn scenarios_json(problem: &crate::problem::Problem) -> Option<serde_json::Value> {
    problem.uncertainty.as_ref()?;
    let base = problem.installation();
    let list: Vec<serde_json::Value> = problem
        .scenarios()
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let mut o = serde_json::Map::new();
            o.insert("id".into(), json!(format!("s{}", i + 1)));
            o.insert("label".into(), json!(s.label));
            // One value per uncertain input (crate::problem::UNCERTAIN_INPUTS).
            for (key, value) in s.json_values(&base) {
                o.insert(key.into(), json!(value));
            }
            serde_json::Value::Object(o)
        })
        .collect();
    Some(serde_json::Value::Array(list))
}

/// `doc` with a `scenarios` key added when the problem has `[uncertainty]` (otherwise unchanged).
pub fn with_scenarios(
    mut doc: serde_json::Value,
    problem: &crate::problem::Problem,
) -> serde_json::Value {
    if let (Some(list), Some(map)) = (scenarios_json(problem), doc.as_object_mut()) {
        map.insert("scenarios".into(), list);
    }
    doc
}

/// The machine settings of `simulation.json` with the derived per-rope drive figures of every case
/// ([`crate::sim::DriveModel::derived`]: `m_s`, `K_p`, `K_i`; the gains follow each case's departure
/// masses); `null` for a rigid sheave.
pub fn machine_summary(
    problem: &crate::problem::Problem,
    ev: &crate::assess::Evaluation,
    responses: &[crate::sim::Response],
) -> serde_json::Value {
    let Some(m) = &problem.machine else {
        return serde_json::Value::Null;
    };
    let derived: Vec<serde_json::Value> = ev
        .cases
        .iter()
        .zip(responses)
        .filter_map(|(c, r)| {
            let figures = r.drive.derived();
            (!figures.is_empty()).then(|| {
                let mut o = serde_json::Map::new();
                o.insert("case".into(), json!(c.label));
                for (name, value) in figures {
                    o.insert(name.into(), json!(value));
                }
                serde_json::Value::Object(o)
            })
        })
        .collect();
    json!({
        "inertia_kg_m2": m.inertia,
        "speed_loop_hz": m.speed_loop,
        "speed_loop_damping": m.speed_loop_damping,
        "eccentricity_m": m.eccentricity,
        "eccentricity_phase_deg": m.eccentricity_phase.to_degrees(),
        "rated_torque_n_m": m.rated_torque,
        "ripple": m.ripple.iter().map(|r| json!({
            "order": r.order,
            "amplitude": r.amplitude,
            "phase_deg": r.phase.to_degrees(),
        })).collect::<Vec<_>>(),
        "m_s_kg": derived.first().map(|d| d["m_s_kg"].clone()),
        "per_case": derived,
    })
}

/// The phase table of a profile as text.
pub fn profile_table(profile: &Profile) -> String {
    const NAMES: [&str; 7] = [
        "jerk up (j1)",
        "constant acceleration",
        "jerk down (j2)",
        "cruise",
        "jerk down (j3)",
        "constant deceleration",
        "jerk up (j4)",
    ];
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<3} {:<22} {:>9} {:>11} {:>10}",
        "#", "phase", "start_s", "duration_s", "jerk_mps3"
    );
    for (i, (p, name)) in profile.phases().iter().zip(NAMES).enumerate() {
        let _ = writeln!(
            o,
            "{:<3} {:<22} {:>9.4} {:>11.4} {:>10.4}",
            i + 1,
            name,
            p.start,
            p.duration,
            p.jerk
        );
    }
    let _ = writeln!(
        o,
        "flight time {:.4} s, peak velocity {:.4} m/s, peak acceleration {:.4} m/s², peak deceleration {:.4} m/s²",
        profile.flight_time(),
        profile.peak_velocity(),
        profile.peak_acceleration(),
        profile.peak_deceleration()
    );
    o
}

/// One column of the time-series CSV: its name (with the unit), the decimals of the full-rate CSV,
/// and the series it reads. The CSV writer and the Python package's arrays both come from
/// [`SERIES_COLUMNS`].
#[derive(Clone, Copy)]
pub struct SeriesColumn {
    /// Column name, e.g. `car_accel_vib_mps2`.
    pub name: &'static str,
    /// Decimals of the full-rate CSV ([`CsvRate::Full`]), and the finest the decimated CSV prints
    /// ([`csv_decimals`]).
    pub decimals: usize,
    /// The values of this column, one per integration step.
    pub values: fn(&crate::sim::Series) -> &[f64],
}

/// The columns of the time-series CSV (SI units, z up): the first nine always, the last three (rim
/// displacement with a coupled drive; counterweight-side sheave tension and traction ratio with a
/// counterweight) only when the model has them ([`series_columns`]). Full-rate precision: 1 µs, 1 µm,
/// 1 µm/s, 1 µm/s², 1 nm, 1 mN, 1 pm of rim displacement, 1e-9 of the ratio — far below any effect the
/// model resolves; the decimated CSV prints each column to [`CSV_RESOLUTION_REL`] of its range
/// ([`csv_decimals`]), never finer than these.
pub const SERIES_COLUMNS: [SeriesColumn; 12] = [
    SeriesColumn {
        name: "t_s",
        decimals: 6,
        values: |s| &s.t,
    },
    SeriesColumn {
        name: "travel_m",
        decimals: 6,
        values: |s| &s.travel,
    },
    SeriesColumn {
        name: "span_m",
        decimals: 6,
        values: |s| &s.span,
    },
    SeriesColumn {
        name: "velocity_mps",
        decimals: 6,
        values: |s| &s.velocity,
    },
    SeriesColumn {
        name: "accel_cmd_mps2",
        decimals: 6,
        values: |s| &s.accel_cmd,
    },
    SeriesColumn {
        name: "car_accel_mps2",
        decimals: 6,
        values: |s| &s.car_accel,
    },
    SeriesColumn {
        name: "car_accel_vib_mps2",
        decimals: 6,
        values: |s| &s.car_accel_vib,
    },
    SeriesColumn {
        name: "car_disp_dyn_m",
        decimals: 9,
        values: |s| &s.disp_dyn,
    },
    SeriesColumn {
        name: "tension_sheave_n",
        decimals: 3,
        values: |s| &s.tension_sheave,
    },
    SeriesColumn {
        name: "rim_disp_m",
        decimals: 12,
        values: |s| &s.rim_disp,
    },
    SeriesColumn {
        name: "tension_cwt_n",
        decimals: 3,
        values: |s| &s.tension_cwt,
    },
    SeriesColumn {
        name: "traction_ratio",
        decimals: 9,
        values: |s| &s.traction_ratio,
    },
];

/// The columns of [`SERIES_COLUMNS`] that `series` has (a column the model does not produce is empty).
pub fn series_columns(series: &crate::sim::Series) -> Vec<&'static SeriesColumn> {
    SERIES_COLUMNS
        .iter()
        .filter(|c| !(c.values)(series).is_empty())
        .collect()
}

/// Smallest sample rate of the time-series CSVs written by default \[Hz\]. The CSVs are for re-plotting
/// and reading the traces; every figure of the JSON documents and the reports is computed from the
/// full-rate signal before decimation, and the report's plots draw the full-rate signal's envelope
/// ([`plot::decimate`]). What a plot resolves sets the rate: a plot line has about 800 pixel columns
/// over a trip and tail of 28 to 43 s on the shipped problems, 19 to 29 per second, so 32 Hz gives
/// every column a sample. Its Nyquist frequency, 16 Hz, lies above the 12.5 Hz corner of the ISO 2631-1 `Wk` weighting
/// and above the first two rope modes of every shipped problem over the whole travel (at most
/// 11.4 Hz, their `campbell` diagrams); the third modes (11 to 44 Hz), which the rope's loss time
/// damps heavily, and the exact peaks are in the full-rate CSV (`--full-rate-csv`). Measured on the
/// seed, midrise and high-rise problems (12 cases): the 32 Hz rows keep the trip's peak-to-peak
/// `car_accel_vib_mps2` within 4.0 % of the full-rate signal's (64 Hz: 0.6 %), `car_disp_dyn_m`
/// within 1.6 % and `tension_sheave_n` within 0.4 %; at 64 Hz the shipped reports could not stay
/// within their 5 MB (the CSVs alone were 6.6 MB, about 4.5 MB at the precision of [`csv_decimals`]).
pub const CSV_RATE_HZ: f64 = 32.0;

/// Resolution of the decimated time-series CSVs relative to each column's range over the trip
/// [-]: a column is printed to the largest power of ten at most this fraction of its range
/// ([`csv_decimals`]). The model's own error on the traces is larger: against a quarter of the
/// step, the seed's peak `a_vib` differs by 4.2e-4 of itself (docs/model.md §4.2), and the
/// requirement is 5e-3; a tenth of a pixel of a 300 px plot is 3e-4 of the range. So a value is
/// never rounded by more than 5e-5 of its column's range, below every effect the traces show, and
/// a peak-to-peak value read from the CSV differs from the rows' exact one by at most 1e-4 of the
/// range. The full-rate CSV keeps the fixed decimals of [`SERIES_COLUMNS`].
pub const CSV_RESOLUTION_REL: f64 = 1e-4;

/// The decimals the decimated CSV prints a column with: `d = −⌊log10(S · CSV_RESOLUTION_REL)⌋`
/// (at least 0, at most `finest`, the column's full-rate decimals), where `S` is the range
/// `max − min` of the column's finite `values` over every sample (not only the rows written), or
/// `|value|` for a constant column; 0 for a column of zeros, `finest` without a finite value. The
/// resolution `10^−d` is then at most `CSV_RESOLUTION_REL · S` and, unless `d` is 0 or `finest`,
/// more than a tenth of it.
pub fn csv_decimals(values: &[f64], finest: usize) -> usize {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return finest;
    }
    let scale = if hi > lo { hi - lo } else { lo.abs() };
    if scale == 0.0 {
        return 0;
    }
    let exponent = (scale * CSV_RESOLUTION_REL).log10().floor();
    if exponent >= 0.0 {
        0
    } else {
        (-exponent as usize).min(finest)
    }
}

/// Which samples the time-series CSVs hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CsvRate {
    /// Samples at least [`CSV_RATE_HZ`] apart in rate ([`csv_row_indices`]).
    #[default]
    Decimated,
    /// Every integration step.
    Full,
}

/// The samples of a series with times `t` \[s\] that the CSV rows hold: every sample at
/// [`CsvRate::Full`]; else the initial state, then greedily the latest sample at most
/// `1 / CSV_RATE_HZ` after the last one kept (at least the next sample), and the last sample. On a
/// uniform step `h` that is every `k`-th step with `k = max(1, ⌊1 / (CSV_RATE_HZ h)⌋)`; on the
/// span-adaptive step it follows the local step, so the rows are never further apart than
/// `1 / CSV_RATE_HZ` unless the step itself is.
pub fn csv_row_indices(t: &[f64], rate: CsvRate) -> Vec<usize> {
    // Absorbs rounding in t_i − t_j when the step is an exact divisor of 1 / R.
    const INTERVAL_SLACK_REL: f64 = 1e-9;
    let n = t.len();
    match rate {
        CsvRate::Full => (0..n).collect(),
        CsvRate::Decimated => {
            let gap = (1.0 + INTERVAL_SLACK_REL) / CSV_RATE_HZ;
            let mut rows = Vec::with_capacity(
                n.min((t.last().copied().unwrap_or(0.0) * CSV_RATE_HZ) as usize + 2),
            );
            if n == 0 {
                return rows;
            }
            let mut j = 0;
            rows.push(0);
            while j + 1 < n {
                let mut i = j + 1;
                while i + 1 < n && t[i + 1] - t[j] <= gap {
                    i += 1;
                }
                rows.push(i);
                j = i;
            }
            rows
        }
    }
}

/// A simulated trip as CSV with the columns of [`series_columns`]: the samples of
/// [`csv_row_indices`] (the initial state, samples at least [`CSV_RATE_HZ`] apart in rate and the
/// last sample, the state at rest after the tail; every sample at [`CsvRate::Full`]). Decimation
/// picks samples, it does not average: every row holds the simulator's values at its time. At
/// [`CsvRate::Full`] each column is printed with its fixed [`SeriesColumn::decimals`]; decimated,
/// with [`csv_decimals`] of the whole series (so the decimals do not depend on which rows are
/// written) and without trailing zeros (`6` for `6.000`, `0` for `-0.00`).
pub fn series_csv(series: &crate::sim::Series, rate: CsvRate) -> String {
    let columns = series_columns(series);
    let cols: Vec<&[f64]> = columns.iter().map(|c| (c.values)(series)).collect();
    let decimals: Vec<usize> = match rate {
        CsvRate::Full => columns.iter().map(|c| c.decimals).collect(),
        CsvRate::Decimated => columns
            .iter()
            .zip(&cols)
            .map(|(c, v)| csv_decimals(v, c.decimals))
            .collect(),
    };
    let picked = csv_row_indices(&series.t, rate);
    let mut o = String::with_capacity(picked.len() * (96 + 24 * (columns.len() - 9)) + 160);
    let names: Vec<&str> = columns.iter().map(|c| c.name).collect();
    o.push_str(&names.join(","));
    o.push('\n');
    for i in picked {
        for (j, (v, &d)) in cols.iter().zip(&decimals).enumerate() {
            if j > 0 {
                o.push(',');
            }
            // An undefined value (the traction ratio while a span is slack at the sheave) is an
            // empty cell.
            if !v[i].is_finite() {
                continue;
            }
            match rate {
                CsvRate::Full => {
                    let _ = write!(o, "{:.*}", d, v[i]);
                }
                CsvRate::Decimated => push_trimmed(&mut o, v[i], d),
            }
        }
        o.push('\n');
    }
    o
}

/// Appends `v` with `d` decimals and without trailing zeros (nor a trailing point); a value that
/// rounds to zero is written `0`, without a sign. Non-finite values print as Rust writes them.
pub fn push_trimmed(o: &mut String, v: f64, d: usize) {
    let start = o.len();
    let _ = write!(o, "{:.*}", d, v);
    if d > 0 && v.is_finite() {
        let kept = o[start..].trim_end_matches('0').trim_end_matches('.').len();
        o.truncate(start + kept);
    }
    if &o[start..] == "-0" {
        o.truncate(start);
        o.push('0');
    }
}

/// The one-line-per-case summary table printed by `simulate` (and echoed in reports).
pub fn case_table(ev: &crate::assess::Evaluation) -> String {
    let mut o = String::new();
    // Scenario-labelled cases (`up-1.00-s12`) widen the first column.
    let w = ev
        .cases
        .iter()
        .map(|c| c.label.len())
        .max()
        .unwrap_or(0)
        .max(10);
    // The registry's metrics with a case-table column, in its order.
    let cols = crate::assess::metric::columns(|c| c.case_table);
    let _ = write!(o, "{:<w$}", "case");
    for (_, col) in &cols {
        let _ = write!(o, " {:>1$}", col.header, col.width);
    }
    o.push('\n');
    for c in &ev.cases {
        let _ = write!(o, "{:<w$}", c.label);
        for (m, col) in &cols {
            let _ = write!(o, " {:>1$}", m.cell(col, ev, c), col.width);
        }
        o.push('\n');
    }
    let s = &ev.safety;
    let _ = writeln!(
        o,
        "safety: S = {:.2} (required {:.2} = max(S_min {:.0}, S_f {:.2}); N_equiv {:.2}, D_t/d {:.1}), dynamic MBL/T_max {:.2}: {}",
        s.factor,
        s.required,
        s.s_min,
        s.s_f,
        s.n_equiv,
        s.d_ratio,
        s.dynamic_factor.unwrap_or(f64::NAN),
        if s.pass { "pass" } else { "FAIL" }
    );
    o
}

/// Which frozen system a Campbell diagram of `r` is computed on, in words.
pub fn campbell_model_name(r: &crate::sim::Response) -> &'static str {
    match &r.counterweight {
        None => "car side, rigid sheave",
        Some(_) => r.drive.frozen_system(),
    }
}

/// The `campbell` object of `results.json` and `simulation.json` for the case `label` (response
/// `r`): the model, the car positions \[m\] (height above the bottom landing), the lowest three
/// frozen-system frequencies per position \[Hz\], the sheave rotation frequency at rated speed
/// \[Hz\], the excitation lines and the crossings; `null` when `c` is `None`.
pub fn campbell_json(
    label: &str,
    r: &crate::sim::Response,
    c: Option<&crate::sim::Campbell>,
) -> serde_json::Value {
    let Some(c) = c else {
        return serde_json::Value::Null;
    };
    json!({
        "case": label,
        "model": campbell_model_name(r),
        "frozen": "spans fixed at each position, v = a = 0, no damping (K_p dropped, K_i kept as the loop spring; rigid-body modes skipped)",
        "positions_m": c.positions_m,
        "frequencies_hz": c.frequencies_hz,
        "rotation_hz": c.rotation_hz,
        "excitations": c.excitations,
        "crossings": c.crossings,
    })
}

/// The Campbell crossings as Markdown list items (`- mode 1 crosses …`), or one sentence when there
/// are none.
pub fn campbell_crossings_md(c: &crate::sim::Campbell) -> String {
    if c.crossings.is_empty() {
        return "No natural frequency crosses an excitation line over the travel.\n".into();
    }
    let mut o = String::new();
    for x in &c.crossings {
        let source = c
            .excitations
            .iter()
            .find(|e| e.order == x.order)
            .map_or("excitation", |e| e.source);
        let _ = writeln!(
            o,
            "- mode {} crosses the {} line (order {}, {:.3} Hz) with the car {:.1} m above the bottom landing",
            x.mode, source, x.order, x.frequency_hz, x.position_m
        );
    }
    o
}
