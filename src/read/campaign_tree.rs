//! A campaign root's layout (SPEC §7, `make campaign`): RESULTS/N{n}/rate{r}/r{k}/ run
//! directories (run.json, committed partials, log.lammps.gz) and RESULTS/rate{r}/, the
//! threshold grids of each rate. Only the directory names are read here.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The subdirectories of `dir` whose names start with `prefix`, as (name, path) in the
/// byte order of their names; none when `dir` does not exist.
pub fn subdirs(dir: &Path, prefix: &str) -> Result<Vec<(String, PathBuf)>> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(Error::io(dir, e)),
    };
    let mut out = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with(prefix) && entry.path().is_dir() {
            out.push((name, entry.path()));
        }
    }
    out.sort();
    Ok(out)
}

/// The names after `rate` of the `rate*` subdirectories of `dir` (`1e-3` of
/// `rate1e-3`), in byte order.
pub fn rate_names(dir: &Path) -> Result<Vec<String>> {
    Ok(subdirs(dir, "rate")?
        .into_iter()
        .map(|(name, _)| name["rate".len()..].to_string())
        .collect())
}

/// Every run directory RESULTS/N*/rate*/r*/, in the byte order of their paths.
pub fn run_dirs(results: &Path) -> Result<Vec<PathBuf>> {
    let mut level = vec![results.to_path_buf()];
    for prefix in ["N", "rate", "r"] {
        let mut next = Vec::new();
        for dir in &level {
            next.extend(subdirs(dir, prefix)?.into_iter().map(|(_, path)| path));
        }
        level = next;
    }
    level.sort_by(|a, b| {
        a.as_os_str()
            .as_encoded_bytes()
            .cmp(b.as_os_str().as_encoded_bytes())
    });
    Ok(level)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subdirectories_by_prefix_in_name_order() {
        let tmp = tempfile::tempdir().unwrap();
        for d in ["rate1e-4", "rate1e-3", "N2048", "rates.txt.d"] {
            std::fs::create_dir_all(tmp.path().join(d)).unwrap();
        }
        std::fs::write(tmp.path().join("rate2e-4"), b"a file").unwrap();
        assert_eq!(rate_names(tmp.path()).unwrap(), ["1e-3", "1e-4", "s.txt.d"]);
        let n: Vec<String> = subdirs(tmp.path(), "N")
            .unwrap()
            .into_iter()
            .map(|d| d.0)
            .collect();
        assert_eq!(n, ["N2048"]);
        assert!(subdirs(&tmp.path().join("absent"), "N").unwrap().is_empty());
    }
}
