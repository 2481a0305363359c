//! The Python module (python/): built with maturin into the project's venv (target/py,
//! from scripts/setup.sh) and checked by pytest (python/tests): bit for bit against
//! this crate's `shearperc-analyze` on a real LAMMPS run, against networkx on random
//! sheared networks, and the documented example (docs/python_example.py) run whole.

mod common;

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The venv's Python when it has what the module's build and tests need.
fn python() -> Option<PathBuf> {
    common::project_python("numpy, maturin, pytest, networkx")
}

#[test]
fn python_module_agrees_with_the_command_line_and_networkx() {
    let Some(py) = python() else { return };
    let build = Command::new("bash")
        .arg(root().join("scripts/python_module.sh"))
        .current_dir(root())
        .output()
        .unwrap();
    assert!(
        build.status.success(),
        "scripts/python_module.sh:\n{}{}",
        String::from_utf8_lossy(&build.stdout),
        String::from_utf8_lossy(&build.stderr)
    );
    let tests = Command::new(&py)
        .args([
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "python/tests",
        ])
        .env("SHEARPERC_ANALYZE", env!("CARGO_BIN_EXE_shearperc-analyze"))
        .current_dir(root())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&tests.stdout);
    assert!(tests.status.success(), "pytest python/tests:\n{stdout}");
    // every test ran (none skipped for a missing package)
    assert!(
        stdout.contains(" passed") && !stdout.contains("skipped"),
        "{stdout}"
    );
}
