//! Output files written atomically, and output paths checked before a run.
//!
//! Every file the programs write (the CSV trace, the SVG figures) is written to a temporary
//! file in the target's own directory and renamed into place when it is complete: an
//! interrupted or failed run leaves either the old file or the new one, never half of one, and
//! no temporary file. [`check_output_file`] and [`check_output_dir`] refuse a path that cannot
//! be written (a missing directory, a directory given as a file, a read-only place) before the
//! run starts, naming the option.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A temporary name next to `path`: `.NAME.PID-N.tmp` in the same directory (so the rename
/// stays on one file system and is atomic).
fn temporary_next_to(path: &Path) -> io::Result<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} does not name a file", path.display()),
        )
    })?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = format!(".{}.{}-{n}.tmp", name.to_string_lossy(), std::process::id());
    Ok(path.with_file_name(tmp))
}

/// Writes the file at `path` atomically: `write` fills a buffered temporary file in the same
/// directory, which is renamed onto `path` only when `write` and the flush succeed; on any
/// error the temporary file is removed and `path` is left as it was.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> io::Result<()> {
    let tmp = temporary_next_to(path)?;
    let result = (|| {
        let mut out = BufWriter::new(File::create(&tmp)?);
        write(&mut out)?;
        out.into_inner().map_err(|e| e.into_error())?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Whether `dir` accepts a new file: a temporary probe is created in it and removed.
fn probe_dir(dir: &Path) -> io::Result<()> {
    let probe = temporary_next_to(&dir.join("probe"))?;
    File::create(&probe)?;
    fs::remove_file(&probe)
}

/// Refuses, before a run, an output file path that cannot be written: empty, an existing
/// directory, an existing read-only file, or a file in a directory that does not exist or
/// does not accept new files. The message names `option` and the path.
pub fn check_output_file(option: &str, path: &Path) -> Result<(), String> {
    let shown = path.display();
    if path.as_os_str().is_empty() {
        return Err(format!("{option}: a path is required, got an empty string"));
    }
    if path.is_dir() {
        return Err(format!("{option} {shown}: is a directory, not a file"));
    }
    if path.file_name().is_none() {
        return Err(format!("{option} {shown}: does not name a file"));
    }
    if let Ok(meta) = fs::metadata(path) {
        if meta.permissions().readonly() {
            return Err(format!("{option} {shown}: the file is read-only"));
        }
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !parent.is_dir() {
        return Err(format!(
            "{option} {shown}: the directory {} does not exist",
            parent.display()
        ));
    }
    probe_dir(parent).map_err(|e| {
        format!(
            "{option} {shown}: cannot write into {}: {e}",
            parent.display()
        )
    })
}

/// Refuses, before a run, an output directory that cannot be written: an existing
/// non-directory, a directory that does not accept new files, or (if `dir` does not exist
/// yet; it is created at the end) a nearest existing ancestor that is not a writable directory.
pub fn check_output_dir(option: &str, dir: &Path) -> Result<(), String> {
    let shown = dir.display();
    if dir.as_os_str().is_empty() {
        return Err(format!("{option}: a path is required, got an empty string"));
    }
    let mut existing = dir;
    while !existing.exists() {
        existing = match existing.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
    }
    if !existing.is_dir() {
        return Err(format!(
            "{option} {shown}: {} is not a directory",
            existing.display()
        ));
    }
    probe_dir(existing).map_err(|e| {
        format!(
            "{option} {shown}: cannot write into {}: {e}",
            existing.display()
        )
    })
}

/// [`write_atomically`] of a whole text.
pub fn write_text_atomically(path: &Path, text: &str) -> io::Result<()> {
    write_atomically(path, |out| out.write_all(text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("asmc-atomic-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_failed_write_leaves_no_file_and_keeps_the_old_one() {
        let dir = scratch("fail");
        let path = dir.join("out.csv");
        let e = write_atomically(&path, |out| {
            out.write_all(b"half a")?;
            Err(io::Error::other("interrupted"))
        });
        assert!(e.is_err());
        assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
        write_text_atomically(&path, "old\n").unwrap();
        let e = write_atomically(&path, |out| {
            out.write_all(b"new but")?;
            Err(io::Error::other("interrupted"))
        });
        assert!(e.is_err());
        assert_eq!(fs::read_to_string(&path).unwrap(), "old\n");
        assert_eq!(entries(&dir), ["out.csv"]);
        write_text_atomically(&path, "new\n").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new\n");
        assert_eq!(entries(&dir), ["out.csv"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unwritable_paths_are_refused_with_the_option() {
        let dir = scratch("check");
        assert!(check_output_file("--csv", &dir.join("a.csv")).is_ok());
        let e = check_output_file("--csv", &dir).unwrap_err();
        assert!(e.starts_with("--csv") && e.contains("directory"), "{e}");
        let e = check_output_file("--csv", &dir.join("missing/a.csv")).unwrap_err();
        assert!(
            e.starts_with("--csv") && e.contains("does not exist"),
            "{e}"
        );
        let e = check_output_file("--csv", Path::new("")).unwrap_err();
        assert!(e.starts_with("--csv"), "{e}");
        let file = dir.join("f");
        fs::write(&file, "x").unwrap();
        let e = check_output_dir("--plots", &file.join("sub")).unwrap_err();
        assert!(
            e.starts_with("--plots") && e.contains("not a directory"),
            "{e}"
        );
        assert!(check_output_dir("--plots", &dir.join("new/deeper")).is_ok());
        assert!(!dir.join("new").exists(), "the check creates nothing");
        let mut perm = fs::metadata(&file).unwrap().permissions();
        perm.set_readonly(true);
        fs::set_permissions(&file, perm).unwrap();
        let e = check_output_file("--csv", &file).unwrap_err();
        assert!(e.contains("read-only"), "{e}");
        assert_eq!(entries(&dir), ["f"], "the probes are removed");
        let mut perm = fs::metadata(&file).unwrap().permissions();
        #[allow(clippy::permissions_set_readonly_false)]
        perm.set_readonly(false);
        fs::set_permissions(&file, perm).unwrap();
        fs::remove_dir_all(&dir).unwrap();
    }
}
