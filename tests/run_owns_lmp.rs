//! `shearperc run` owns its `lmp` (issue 13): lmp runs in a process group of its own,
//! which SIGTERM (or SIGINT) of `shearperc run` terminates with it; while lmp lives,
//! it holds the run's lock, so a resume refuses. A stand-in lmp (a shell script that
//! records its pid and sleeps) takes LAMMPS' place.

mod common;

use std::path::Path;

/// Whether `pid` runs (a zombie that no reaper has collected yet has ended).
fn alive(pid: i32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(stat) => stat
            .rsplit(')')
            .next()
            .is_some_and(|rest| !rest.trim_start().starts_with('Z')),
        Err(_) => false,
    }
}

/// Poll `ready` up to `tries` times 100 ms apart (a bound, not a timing assertion).
fn wait_for(tries: u32, ready: impl Fn() -> bool) -> bool {
    (0..tries).any(|_| {
        if ready() {
            return true;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
        false
    })
}

#[test]
fn terminating_run_terminates_its_lmp() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let deck = common::shearperc()
        .args([
            "deck",
            "--n",
            "64",
            "--rate",
            "1e-3",
            "--configs",
            "2",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        deck.status.success(),
        "{}",
        String::from_utf8_lossy(&deck.stderr)
    );
    let pid_file = tmp.path().join("lmp.pid");
    let fake = tmp.path().join("fake-lmp");
    std::fs::write(
        &fake,
        format!(
            // `-h` (shearperc run asks for the styles first) answers at once
            "#!/bin/sh\n[ \"$1\" = -h ] && exit 0\necho $$ > {}\nexec sleep 300\n",
            pid_file.display()
        ),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let mut run = common::shearperc()
        .args(["run", "--lmp"])
        .arg(&fake)
        .arg(&dir)
        .spawn()
        .unwrap();
    let read_pid =
        |p: &Path| -> Option<i32> { std::fs::read_to_string(p).ok()?.trim().parse().ok() };
    assert!(
        wait_for(300, || read_pid(&pid_file).is_some()),
        "the stand-in lmp started"
    );
    let lmp = read_pid(&pid_file).unwrap();
    // its own process group, not the runner's
    // SAFETY: getpgid only reads.
    let (group, runner_group) = unsafe { (libc::getpgid(lmp), libc::getpgid(run.id() as i32)) };
    assert_eq!(group, lmp, "lmp leads a process group of its own");
    assert_ne!(group, runner_group);
    // while lmp lives a resume refuses, naming the holder
    let resume = common::shearperc()
        .args(["run", "--lmp"])
        .arg(&fake)
        .arg(&dir)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&resume.stdout).to_string()
        + &String::from_utf8_lossy(&resume.stderr);
    assert!(said.contains(&format!("pid {}", run.id())), "{said}");
    // SAFETY: signals the runner this test started.
    unsafe { libc::kill(run.id() as i32, libc::SIGTERM) };
    let status = run.wait().unwrap();
    assert!(!status.success());
    assert!(
        wait_for(300, || !alive(lmp)),
        "lmp {lmp} terminated with the runner"
    );
}
