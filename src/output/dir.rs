//! The output directory: refuses to overwrite without `--force`, and writes every file
//! under a temporary name first, so an interrupted run never leaves a truncated file.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Files and folders this program writes into an output directory; `--force` removes
/// these (and only these) before a new run.
pub const OWNED: [&str; 5] = [
    "summary.json",
    "telemetry.csv",
    "telemetry.parquet",
    "frames",
    "plots",
];

/// Removes the files and folders `names` from `root` (what an earlier run of this
/// program wrote there), leaving anything else.
pub fn remove_owned(root: &Path, names: &[&str]) -> Result<()> {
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

#[derive(Debug, Clone)]
pub struct OutputDir {
    root: PathBuf,
}

impl OutputDir {
    /// Checks `root` may be written. Creates nothing yet: call [`OutputDir::create`]
    /// once the input is known to be good.
    pub fn check(root: &Path, force: bool) -> Result<OutputDir> {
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
        if root.exists() {
            if !root.is_dir() {
                return Err(Error::Usage(format!(
                    "--out '{}' exists and is not a directory",
                    root.display()
                )));
            }
            let non_empty = fs::read_dir(root)
                .map_err(|e| Error::io(format!("cannot read '{}'", root.display()), e))?
                .next()
                .is_some();
            if non_empty && !force {
                return Err(Error::OutputExists {
                    path: root.to_path_buf(),
                });
            }
        }
        Ok(OutputDir {
            root: root.to_path_buf(),
        })
    }

    /// Creates the directory, removing what an earlier run of this program left there.
    pub fn create(&self) -> Result<()> {
        fs::create_dir_all(&self.root)
            .map_err(|e| Error::io(format!("cannot create '{}'", self.root.display()), e))?;
        remove_owned(&self.root, &OWNED)
    }

    pub fn path(&self) -> &Path {
        &self.root
    }

    pub fn join(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// Creates a subdirectory (e.g. `frames`).
    pub fn subdir(&self, name: &str) -> Result<PathBuf> {
        let p = self.root.join(name);
        fs::create_dir_all(&p)
            .map_err(|e| Error::io(format!("cannot create '{}'", p.display()), e))?;
        Ok(p)
    }
}

/// The temporary name a file is written under before it is renamed into place.
pub fn temp_name(path: &Path) -> PathBuf {
    let mut name = std::ffi::OsString::from(".");
    name.push(path.file_name().unwrap_or_default());
    name.push(".part");
    path.with_file_name(name)
}

/// Writes `bytes` to `path` via a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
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
