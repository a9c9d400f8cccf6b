//! The output directory: refuses to overwrite without `--force`, and writes every file
//! under a temporary name first, so an interrupted run never leaves a truncated file.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Files and folders `render` and `simulate` write into an output directory; `--force`
/// removes these (and only these) before a new run.
pub(crate) const OWNED: [&str; 5] = [
    "summary.json",
    "telemetry.csv",
    "telemetry.parquet",
    "frames",
    "plots",
];

/// What of an output directory's earlier contents this program may remove: the rule
/// whose mistake once deleted a user's folder, so every command states it here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Owned {
    /// These files and folders, nothing else (a run's folder, a sweep's folder).
    Names(&'static [&'static str]),
    /// Everything in it: a folder the program names and fills alone (`plots/`).
    Everything,
}

/// An output directory, checked: absent, empty, or (with `--force`) holding an earlier
/// run's files, which `OutputDir::create` removes as [`Owned`] allows.
#[derive(Debug, Clone)]
pub struct OutputDir {
    root: PathBuf,
    owned: Owned,
    /// Whether it held anything at the check (and so has something to remove).
    stale: bool,
}

impl OutputDir {
    /// Checks `root` may be written: a non-empty directory only with `force`, when
    /// `owned` says what of it may go. Creates and removes nothing yet: call
    /// `OutputDir::create` once the input is known to be good.
    pub fn check(root: &Path, force: bool, owned: Owned) -> Result<OutputDir> {
        let stale = Self::holds_anything(root)?;
        if stale && !force {
            return Err(Error::OutputExists {
                path: root.to_path_buf(),
            });
        }
        Ok(OutputDir {
            root: root.to_path_buf(),
            owned,
            stale,
        })
    }

    /// Whether `root` exists and holds anything; an error (bad input) when it, or the
    /// nearest of its ancestors that exists, is not a directory.
    pub(crate) fn holds_anything(root: &Path) -> Result<bool> {
        // The nearest existing ancestor must be a directory, or nothing can be created
        // below it: bad input, said before anything runs.
        if let Some(a) = root.ancestors().skip(1).find(|a| a.exists()) {
            if !a.is_dir() {
                return Err(Error::Usage(format!(
                    "--out '{}': '{}' is a file, not a directory",
                    root.display(),
                    a.display()
                )));
            }
        }
        if !root.exists() {
            return Ok(false);
        }
        if !root.is_dir() {
            return Err(Error::Usage(format!(
                "--out '{}' exists and is not a directory",
                root.display()
            )));
        }
        Ok(fs::read_dir(root)
            .map_err(|e| Error::io(format!("cannot read '{}'", root.display()), e))?
            .next()
            .is_some())
    }

    /// Creates the directory, removing what an earlier run of this program left there
    /// (as [`Owned`] allows).
    pub(crate) fn create(&self) -> Result<()> {
        if self.stale {
            match self.owned {
                Owned::Names(names) => remove_owned(&self.root, names)?,
                // (It may be gone already: `render --force --plots` clears the run's
                // folder, plots included, before its plots folder.)
                Owned::Everything if self.root.exists() => {
                    fs::remove_dir_all(&self.root).map_err(|e| {
                        Error::io(format!("cannot remove old '{}'", self.root.display()), e)
                    })?
                }
                Owned::Everything => {}
            }
        }
        fs::create_dir_all(&self.root)
            .map_err(|e| Error::io(format!("cannot create '{}'", self.root.display()), e))
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.root
    }

    /// A path inside it.
    pub fn join(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// Creates a subdirectory (e.g. `frames`).
    pub(crate) fn subdir(&self, name: &str) -> Result<PathBuf> {
        let p = self.root.join(name);
        fs::create_dir_all(&p)
            .map_err(|e| Error::io(format!("cannot create '{}'", p.display()), e))?;
        Ok(p)
    }
}

/// Removes the files and folders `names` from `root` (what an earlier run of this
/// program wrote there), leaving anything else.
fn remove_owned(root: &Path, names: &[&str]) -> Result<()> {
    for name in names {
        let p = root.join(name);
        let res = if p.is_dir() {
            fs::remove_dir_all(&p)
        } else if p.exists() {
            fs::remove_file(&p)
        } else {
            Ok(())
        };
        res.map_err(|e| Error::io(format!("cannot remove old '{}'", p.display()), e))?;
    }
    Ok(())
}

/// The temporary name a file is written under before it is renamed into place.
pub(crate) fn temp_name(path: &Path) -> PathBuf {
    let mut name = std::ffi::OsString::from(".");
    name.push(path.file_name().unwrap_or_default());
    name.push(".part");
    path.with_file_name(name)
}

/// Writes `bytes` to `path` via a temporary file and a rename.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temp_name(path);
    let res = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.flush()?;
        fs::rename(&tmp, path)
    })();
    res.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        Error::io(format!("cannot write '{}'", path.display()), e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(name: &str, files: &[&str]) -> PathBuf {
        let d = std::env::temp_dir().join(format!("outdir-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        for f in files {
            fs::write(d.join(f), b"x").unwrap();
        }
        d
    }

    #[test]
    fn a_non_empty_folder_needs_force_and_then_loses_only_what_is_owned() {
        let d = folder("names", &["summary.json", "notes.txt"]);
        let e = OutputDir::check(&d, false, Owned::Names(&OWNED)).unwrap_err();
        assert!(matches!(e, Error::OutputExists { .. }), "{e}");
        OutputDir::check(&d, true, Owned::Names(&OWNED))
            .unwrap()
            .create()
            .unwrap();
        assert!(!d.join("summary.json").exists());
        assert!(
            d.join("notes.txt").exists(),
            "a user's file survives --force"
        );
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_owned_folder_is_emptied_whole_even_if_already_gone() {
        let d = folder("all", &["a.png", "b.png"]);
        let out = OutputDir::check(&d, true, Owned::Everything).unwrap();
        fs::remove_dir_all(&d).unwrap();
        out.create().unwrap();
        assert!(d.is_dir() && fs::read_dir(&d).unwrap().next().is_none());
        let d2 = folder("all2", &["a.png"]);
        OutputDir::check(&d2, true, Owned::Everything)
            .unwrap()
            .create()
            .unwrap();
        assert!(fs::read_dir(&d2).unwrap().next().is_none());
        fs::remove_dir_all(&d).unwrap();
        fs::remove_dir_all(&d2).unwrap();
    }
}
