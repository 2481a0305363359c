//! How a task starts its MPI ranks: what MPI this lmp was built with, what srun
//! offers, and the launcher chosen from them.

use super::*;

/// Which MPI this lmp was built with, from its `-h` banner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LmpMpi {
    OpenMpi,
    Mpich,
    /// Built without MPI (LAMMPS' MPI STUBS): one rank only.
    Serial,
    /// An unknown MPI, or lmp did not run here.
    Other,
}

pub fn lmp_mpi(lmp: &Path) -> LmpMpi {
    let text = Command::new(lmp)
        .arg("-h")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).to_string())
        .unwrap_or_default();
    let mpi_line = text.lines().find(|l| l.starts_with("MPI v")).unwrap_or("");
    if mpi_line.contains("STUBS") {
        LmpMpi::Serial
    } else if mpi_line.contains("Open MPI") {
        LmpMpi::OpenMpi
    } else if mpi_line.contains("MPICH") || mpi_line.contains("Intel") {
        LmpMpi::Mpich
    } else {
        LmpMpi::Other
    }
}

/// MPI plugin types of this SLURM (`srun --mpi=list`), e.g. ["pmix", "none", "pmi2"].
pub fn srun_mpi_types() -> Vec<String> {
    let Ok(out) = Command::new("srun").arg("--mpi=list").output() else {
        return Vec::new();
    };
    // 22.05 prints the list on stderr, newer versions on stdout
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    text.lines()
        .map(|l| l.trim().trim_start_matches("srun:").trim())
        .filter(|l| {
            !l.is_empty()
                && !l.contains(' ')
                && !l.ends_with(':')
                && l.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
        .map(str::to_string)
        .collect()
}

/// How the tasks of one group start LAMMPS, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SlurmLaunch {
    pub kind: LaunchKind,
    /// srun and its MPI flag when kind is Srun.
    pub srun: Vec<String>,
    pub why: String,
}

/// The launcher for `ranks` ranks: `requested` "auto" picks lmp itself for one rank;
/// for more, `srun --mpi=pmix` for an Open MPI lmp when SLURM offers pmix, `srun
/// --mpi=pmi2` for MPICH when it offers pmi2, else `mpirun` (the `--mpirun` flags), which
/// takes the hosts from the allocation. An explicit "srun" that cannot work is an error
/// here, before anything is submitted.
pub fn choose_launch(
    requested: &str,
    ranks: u32,
    mpi: LmpMpi,
    mpi_types: &[String],
) -> Result<SlurmLaunch> {
    if mpi == LmpMpi::Serial && ranks > 1 {
        return Err(SimulationError::Invalid(format!(
            "{ranks} ranks asked for, but this lmp is built without MPI (MPI STUBS): it would run \
             {ranks} independent copies of the same run; use --ranks 1 (or ranks 1 in the grid) or an \
             MPI build of LAMMPS"
        )));
    }
    let srun_type = srun_plugin(mpi, ranks, mpi_types);
    let offered = offered_plugins(mpi_types);
    match requested {
        "direct" => direct_launch(ranks),
        "mpirun" => Ok(SlurmLaunch {
            kind: LaunchKind::Mpirun,
            srun: Vec::new(),
            why: "mpirun inside the allocation (--slurm-launcher mpirun)".into(),
        }),
        "srun" => match srun_type {
            Some(t) => Ok(srun_launch(t, mpi, &offered)),
            None => Err(SimulationError::Invalid(format!(
                "--slurm-launcher srun cannot start this lmp: its MPI is {mpi:?} and SLURM's MPI \
                 plugins are {offered} (Open MPI needs pmix: on Debian `apt-get install libpmix-dev` on \
                 every node, or scripts/setup-slurm.sh; MPICH needs pmi2). Use --slurm-launcher mpirun \
                 (the default when srun cannot work)"
            ))),
        },
        "auto" => Ok(auto_launch(ranks, srun_type, mpi, &offered)),
        other => Err(SimulationError::Invalid(format!(
            "--slurm-launcher {other:?}: expected auto, direct, srun or mpirun"
        ))),
    }
}

/// The srun MPI plugin that starts `ranks` ranks of an lmp built with `mpi`, if SLURM
/// offers it (`mpi_types`): pmix for Open MPI, pmi2 for MPICH, "none" for one rank of
/// an unknown MPI.
fn srun_plugin(mpi: LmpMpi, ranks: u32, mpi_types: &[String]) -> Option<&'static str> {
    let has = |t: &str| mpi_types.iter().any(|m| m == t);
    match mpi {
        LmpMpi::OpenMpi if has("pmix") => Some("pmix"),
        LmpMpi::Mpich if has("pmi2") => Some("pmi2"),
        LmpMpi::Other if ranks == 1 => Some("none"),
        _ => None,
    }
}

/// SLURM's MPI plugins as a message names them.
fn offered_plugins(mpi_types: &[String]) -> String {
    if mpi_types.is_empty() {
        "none found (srun --mpi=list)".to_string()
    } else {
        mpi_types.join(", ")
    }
}

/// `srun --mpi=PLUGIN`, and why (lmp's MPI, the plugins SLURM `offered`).
fn srun_launch(plugin: &str, mpi: LmpMpi, offered: &str) -> SlurmLaunch {
    SlurmLaunch {
        kind: LaunchKind::Srun,
        srun: vec!["srun".into(), format!("--mpi={plugin}")],
        why: format!("srun --mpi={plugin}: lmp's MPI is {mpi:?}, SLURM offers {offered}"),
    }
}

/// `--slurm-launcher direct`: lmp itself, which starts one rank only.
fn direct_launch(ranks: u32) -> Result<SlurmLaunch> {
    if ranks > 1 {
        return Err(SimulationError::Invalid(format!(
            "--slurm-launcher direct starts one rank, but a group has {ranks} ranks"
        )));
    }
    Ok(SlurmLaunch {
        kind: LaunchKind::Direct,
        srun: Vec::new(),
        why: "lmp itself (one rank)".into(),
    })
}

/// `--slurm-launcher auto`: lmp itself for one rank; for more, srun with `srun_type`
/// when there is one that starts MPI ranks, else mpirun inside the allocation.
fn auto_launch(ranks: u32, srun_type: Option<&str>, mpi: LmpMpi, offered: &str) -> SlurmLaunch {
    if ranks == 1 {
        return SlurmLaunch {
            kind: LaunchKind::Direct,
            srun: Vec::new(),
            why: "lmp itself (one rank: no MPI launcher needed)".into(),
        };
    }
    match srun_type {
        Some(t) if t != "none" => srun_launch(t, mpi, offered),
        _ => SlurmLaunch {
            kind: LaunchKind::Mpirun,
            srun: Vec::new(),
            why: format!(
                "mpirun inside the allocation: lmp's MPI is {mpi:?} and SLURM offers {offered}, \
                 so srun cannot start it"
            ),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn types(t: &[&str]) -> Vec<String> {
        t.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_default_launcher_works_on_debian_openmpi_with_or_without_pmix() {
        let one = choose_launch("auto", 1, LmpMpi::OpenMpi, &types(&["none"])).unwrap();
        assert_eq!(one.kind, LaunchKind::Direct);
        let pmix = choose_launch(
            "auto",
            4,
            LmpMpi::OpenMpi,
            &types(&["pmix", "none", "pmi2"]),
        )
        .unwrap();
        assert_eq!(pmix.kind, LaunchKind::Srun);
        assert_eq!(pmix.srun, vec!["srun", "--mpi=pmix"]);
        let no_pmix = choose_launch("auto", 4, LmpMpi::OpenMpi, &types(&["none", "pmi2"])).unwrap();
        assert_eq!(no_pmix.kind, LaunchKind::Mpirun);
        let mpich = choose_launch("auto", 2, LmpMpi::Mpich, &types(&["pmi2"])).unwrap();
        assert_eq!(mpich.srun, vec!["srun", "--mpi=pmi2"]);
        let err = choose_launch("srun", 4, LmpMpi::OpenMpi, &types(&["none"]))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("libpmix-dev") && err.contains("mpirun"),
            "{err}"
        );
        assert!(choose_launch("direct", 2, LmpMpi::OpenMpi, &[]).is_err());
        let serial = choose_launch("auto", 2, LmpMpi::Serial, &types(&["pmix"]))
            .unwrap_err()
            .to_string();
        assert!(serial.contains("without MPI"), "{serial}");
        assert_eq!(
            choose_launch("auto", 1, LmpMpi::Serial, &[]).unwrap().kind,
            LaunchKind::Direct
        );
    }
}
