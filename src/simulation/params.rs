//! Parameters of one sheared-packing run, their validation, and the quantities derived
//! from them (box size, step counts), after the paper's Methods and SPEC §1.
//!
//! Units are LAMMPS `lj` units with the small-disk diameter d0 = 1 as length, the mass of
//! a unit-density disk of area pi R^2 as mass, and tau0 = gamma_n d0^2 / Kn = 1 as time
//! when Kn = gamma_n = 1.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use thiserror::Error;

/// Radius of the small disks (type 1), in d0.
pub const RADIUS_SMALL: f64 = 0.5;
/// Radius of the large disks (type 2), in d0.
pub const RADIUS_LARGE: f64 = 0.7;
/// Fewest particles accepted: the box side must stay well above the largest contact
/// distance (1.4 d0) even at the largest tilt Lx/2, where the cell's narrowest width is
/// 0.89 L; N = 32 gives L = 6.6 d0 at phi = 0.86.
pub const MIN_PARTICLES: u64 = 32;
/// Largest contacts per small disk used in the stability bound of [`stability_limit`].
pub const MAX_CONTACTS_PER_DISK: f64 = 6.0;
/// Serial speed of the deck without dumps, atom-steps per CPU second, measured at each N
/// of the paper's grid with `scripts/speed_by_n.sh` (docs/producer.md: a shared 2-core
/// machine, so a free core is likely faster). Used for restart intervals, SLURM walltimes
/// and sweep cost estimates; `--atom-steps-per-second` overrides it.
pub const MEASURED_SPEED: &[(u64, f64)] = &[
    (2048, 1.17e7),
    (4096, 1.03e7),
    (8192, 9.0e6),
    (16384, 6.3e6),
    (32768, 4.1e6),
    (65536, 3.2e6),
];

/// [`MEASURED_SPEED`] at `n`, interpolated in log N, constant beyond the table's ends.
pub fn measured_speed(n: u64) -> f64 {
    let table = MEASURED_SPEED;
    let (first, last) = (table[0], table[table.len() - 1]);
    if n <= first.0 {
        return first.1;
    }
    if n >= last.0 {
        return last.1;
    }
    let i = table
        .iter()
        .position(|&(m, _)| m >= n)
        .expect("n is inside the table");
    let ((n0, s0), (n1, s1)) = (table[i - 1], table[i]);
    let t = ((n as f64).ln() - (n0 as f64).ln()) / ((n1 as f64).ln() - (n0 as f64).ln());
    s0 + t * (s1 - s0)
}
/// Wall time between restart files aimed at by the default restart interval, seconds.
pub const RESTART_TARGET_SECONDS: f64 = 600.0;
/// Atom-dump columns the deck knows how to write.
pub const ATOM_COLUMNS_ALLOWED: &[&str] = &["id", "type", "radius", "x", "y", "vx", "vy", "mass"];
/// Atom-dump columns written by default: what the analysis reads (SPEC §7).
pub const ATOM_COLUMNS_DEFAULT: &[&str] = &["id", "type", "radius", "x", "y"];

/// Steps of the overlap-removal stage with capped displacement (`fix nve/limit`).
pub const RELAX_LIMITED_STEPS: u64 = 400;
/// Steps of the damped relaxation after it (`fix viscous`), 100 tau0 at dt = 0.05.
pub const RELAX_DAMPED_STEPS: u64 = 2000;

/// A parameter that cannot make a run, named as on the command line.
#[derive(Debug, Error, PartialEq)]
pub enum ParamError {
    #[error("--phi {phi}: the packing fraction must lie strictly between 0 and 1")]
    PhiOutOfRange { phi: f64 },
    #[error("--n {n}: a 1:1 bidisperse mixture needs an even number of particles")]
    OddParticles { n: u64 },
    #[error(
        "--n {n}: too few particles; at least {min} keep the box side above 4 large diameters"
    )]
    TooFewParticles { n: u64, min: u64 },
    #[error("--rate {rate}: the shear rate must be a positive number (1/tau0)")]
    NonPositiveRate { rate: f64 },
    #[error("--{name} {value}: must be a positive, finite number")]
    NotPositive { name: &'static str, value: f64 },
    #[error("--{name} {value}: must be a finite number >= 0")]
    Negative { name: &'static str, value: f64 },
    #[error(
        "--dt {dt}: at or beyond the stability limit {limit:.4} tau0 of velocity Verlet \
         (dt < 2/omega_max, omega_max^2 = 2*{contacts}*Kn/m_small for a small disk with {contacts} contacts); \
         use a smaller dt (0.05 is the default)"
    )]
    TimestepUnstable { dt: f64, limit: f64, contacts: f64 },
    #[error("--seed {seed}: LAMMPS needs 1 <= seed <= {max}")]
    SeedOutOfRange { seed: u64, max: u64 },
    #[error("--configs {configs}: at least one configuration must be sampled")]
    NoConfigs { configs: u64 },
    #[error("--restart-every {every}: must be at least one configuration")]
    ZeroRestartEvery { every: u64 },
    #[error(
        "--strain-between {strain}: shorter than one step (rate*dt = {per_step}); \
         raise it or lower --dt"
    )]
    StrainBetweenTooSmall { strain: f64, per_step: f64 },
    #[error(
        "--{name} {value}: the step plan overflows: {detail}; LAMMPS takes at most \
         {limit} here"
    )]
    StepOverflow {
        name: &'static str,
        value: String,
        detail: String,
        limit: u64,
    },
    #[error("atom column {name:?} is not one the deck can dump (allowed: {allowed})")]
    UnknownAtomColumn { name: String, allowed: String },
    #[error("atom columns must include id, radius, x and y (the analysis reads them); got {got}")]
    MissingAtomColumn { got: String },
}

/// Everything that defines one run, as given on the command line (`shearperc deck`,
/// whose flags, declared in the binary, are these fields) or by a sweep grid.
/// Serialized (with the derived [`RunPlan`]) into the run's `run.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunParams {
    /// Number of disks N (even: half R = 0.5, half R = 0.7).
    pub n_particles: u64,
    /// Packing fraction phi = sum(pi R^2) / (Lx Ly), in (0, 1).
    pub phi: f64,
    /// Shear rate, 1/tau0.
    pub rate: f64,
    /// Seed of the random placement (LAMMPS `create_atoms random`; type 2 uses seed + 1).
    pub seed: u64,
    /// Normal stiffness Kn, force per d0.
    pub kn: f64,
    /// Normal damping gamma_n, 1/tau0 (force -M_eff gamma_n v_n).
    pub gamma_n: f64,
    /// Timestep, tau0 (stable below sqrt(m_small / (3 Kn)) = 0.512 for Kn = 1).
    pub dt: f64,
    /// Strain sheared before the first frame (transient to steady state).
    pub strain_discard: f64,
    /// Strain between frames [default: 1/Ly, the top of the box moves one d0].
    pub strain_between: Option<f64>,
    /// Number of frames (configurations) sampled.
    pub configs: u64,
    /// Compression of the dumps: none (`atoms.dump`), gzip (`.dump.gz`, frames
    /// compressed with `gzip -1` at each segment end) or zstd (`.dump.zst`, LAMMPS'
    /// `custom/zstd` and `local/zstd` at zstd's default level 3). `--gzip` is an alias
    /// of `--compression gzip`; run.json and grid files with `"gzip": true|false` read
    /// as gzip|none.
    #[serde(alias = "gzip", deserialize_with = "compression_or_gzip_flag")]
    pub compression: Compression,
    /// Configurations between restart files [default: about ten minutes of wall time].
    pub restart_every: Option<u64>,
    /// Columns of the atoms dump (comma separated; id, radius, x, y required; type, vx,
    /// vy, mass optional).
    pub atom_columns: Vec<String>,
}

/// How a run's dumps are stored.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Compression {
    /// Plain text (`atoms.dump`, `pairs.dump`).
    #[default]
    None,
    /// gzip (`.dump.gz`): frames written plain and compressed with `gzip -1` at every
    /// segment end (a multi-member gzip stream once concatenated).
    Gzip,
    /// zstd (`.dump.zst`): LAMMPS' `dump custom/zstd` and `local/zstd` (zstd level 3),
    /// one zstd frame per dump frame, concatenated into one stream.
    Zstd,
}

impl Compression {
    /// The dumps' file name ending.
    pub fn dump_ext(self) -> &'static str {
        match self {
            Compression::None => ".dump",
            Compression::Gzip => ".dump.gz",
            Compression::Zstd => ".dump.zst",
        }
    }
}

/// `"compression": "none"|"gzip"|"zstd"`, or the older `"gzip": true|false`.
pub fn compression_or_gzip_flag<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Compression, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Either {
        Flag(bool),
        Name(Compression),
    }
    Ok(
        match Either::deserialize(d).map_err(|_| {
            serde::de::Error::custom(
            "expected \"compression\": \"none\", \"gzip\" or \"zstd\" (or \"gzip\": true|false)",
        )
        })? {
            Either::Flag(true) => Compression::Gzip,
            Either::Flag(false) => Compression::None,
            Either::Name(c) => c,
        },
    )
}

impl RunParams {
    /// The paper's parameters (Kn = gamma_n = 1, phi = 0.86, dt = 0.05) at size `n`, `rate`.
    pub fn paper(n_particles: u64, rate: f64, seed: u64) -> RunParams {
        RunParams {
            n_particles,
            phi: 0.86,
            rate,
            seed,
            kn: 1.0,
            gamma_n: 1.0,
            dt: 0.05,
            strain_discard: 1.0,
            strain_between: None,
            configs: 1500,
            compression: Compression::Gzip,
            restart_every: None,
            atom_columns: ATOM_COLUMNS_DEFAULT.iter().map(|s| s.to_string()).collect(),
        }
    }
}

/// Mass of a disk of radius `r` at unit areal density: pi r^2.
pub fn disk_mass(radius: f64) -> f64 {
    PI * radius * radius
}

/// Largest stable timestep of velocity Verlet for the contact network, tau0.
///
/// A harmonic mode of angular frequency omega is stable for dt < 2/omega. The stiffest
/// mode of a spring network is bounded (Gershgorin) by omega_max^2 <= 2 z Kn / m for a
/// disk of mass m with z contacts; the lightest disk is a small one (m = pi/4) with at most
/// z = 6 contacts, so dt_max = 2 / sqrt(12 Kn / m_small) = sqrt(m_small / (3 Kn)) = 0.512 for
/// Kn = 1, where SPEC §1 measured failure above ~0.5. Accuracy needs much less (dt = 0.05:
/// restitution error ~4%).
pub fn stability_limit(kn: f64) -> f64 {
    2.0 / (2.0 * MAX_CONTACTS_PER_DISK * kn / disk_mass(RADIUS_SMALL)).sqrt()
}

/// Quantities derived from valid [`RunParams`]: the box and every step count of the deck.
/// Timesteps count from the start of shear (the deck resets the timestep to 0 there), so
/// the strain of a frame at timestep t is `rate * dt * t`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunPlan {
    /// Small (type 1, R = 0.5) and large (type 2, R = 0.7) disk counts.
    pub n_small: u64,
    pub n_large: u64,
    /// Side of the square box, Lx = Ly, d0.
    pub box_side: f64,
    /// Strain between frames actually used: steps_between * rate * dt.
    pub strain_between: f64,
    /// Steps between frames.
    pub steps_between: u64,
    /// Timestep of the first frame (a multiple of steps_between, >= strain_discard/(rate dt)).
    pub first_frame_step: u64,
    /// Timestep of the last frame; the run ends there.
    pub last_frame_step: u64,
    /// Steps between restart files (a multiple of steps_between).
    pub restart_every_steps: u64,
    /// Steps of the two relaxation stages before shear.
    pub relax_limited_steps: u64,
    pub relax_damped_steps: u64,
    /// Stability limit of dt (see [`stability_limit`]).
    pub dt_limit: f64,
}

impl RunPlan {
    /// Timesteps of every frame, in order.
    pub fn frame_steps(&self) -> impl Iterator<Item = u64> + '_ {
        (self.first_frame_step..=self.last_frame_step).step_by(self.steps_between as usize)
    }

    /// Number of frames.
    pub fn frames(&self) -> u64 {
        (self.last_frame_step - self.first_frame_step) / self.steps_between + 1
    }

    /// Total timesteps of the run (relaxation plus shear).
    pub fn total_steps(&self) -> u64 {
        self.relax_limited_steps + self.relax_damped_steps + self.last_frame_step
    }
}

/// Checks every parameter and derives the run's plan; nothing is written.
pub fn plan(p: &RunParams) -> Result<RunPlan, ParamError> {
    check_params(p)?;
    let dt_limit = stability_limit(p.kn);
    let n_small = p.n_particles / 2;
    let n_large = p.n_particles - n_small;
    let disk_area =
        n_small as f64 * disk_mass(RADIUS_SMALL) + n_large as f64 * disk_mass(RADIUS_LARGE);
    let box_side = (disk_area / p.phi).sqrt();
    let per_step = p.rate * p.dt;
    let steps_between = steps_between_frames(p, box_side)?;
    let (first_frame_step, last_frame_step) = frame_steps(p, steps_between)?;
    let restart_configs = match p.restart_every {
        Some(k) => k,
        None => {
            let steps_target =
                measured_speed(p.n_particles) * RESTART_TARGET_SECONDS / p.n_particles as f64;
            ((steps_target / steps_between as f64).floor() as u64).max(1)
        }
    };
    Ok(RunPlan {
        n_small,
        n_large,
        box_side,
        strain_between: steps_between as f64 * per_step,
        steps_between,
        first_frame_step,
        last_frame_step,
        // no longer than the whole shear (then restart files come only at stage ends)
        restart_every_steps: restart_configs.min(last_frame_step.div_ceil(steps_between).max(1))
            * steps_between,
        relax_limited_steps: RELAX_LIMITED_STEPS,
        relax_damped_steps: RELAX_DAMPED_STEPS,
        dt_limit,
    })
}

/// Each parameter on its own: ranges, parity, the timestep's stability, LAMMPS' seed
/// range, frames and restarts, the atom columns.
fn check_params(p: &RunParams) -> Result<(), ParamError> {
    if !(p.phi > 0.0 && p.phi < 1.0) {
        return Err(ParamError::PhiOutOfRange { phi: p.phi });
    }
    if p.n_particles % 2 == 1 {
        return Err(ParamError::OddParticles { n: p.n_particles });
    }
    if p.n_particles < MIN_PARTICLES {
        return Err(ParamError::TooFewParticles {
            n: p.n_particles,
            min: MIN_PARTICLES,
        });
    }
    if !(p.rate > 0.0 && p.rate.is_finite()) {
        return Err(ParamError::NonPositiveRate { rate: p.rate });
    }
    for (name, value) in [("kn", p.kn), ("gamma-n", p.gamma_n), ("dt", p.dt)] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(ParamError::NotPositive { name, value });
        }
    }
    if !(p.strain_discard >= 0.0 && p.strain_discard.is_finite()) {
        return Err(ParamError::Negative {
            name: "strain-discard",
            value: p.strain_discard,
        });
    }
    let dt_limit = stability_limit(p.kn);
    if p.dt >= dt_limit {
        return Err(ParamError::TimestepUnstable {
            dt: p.dt,
            limit: dt_limit,
            contacts: MAX_CONTACTS_PER_DISK,
        });
    }
    // create_atoms uses seed and seed + 1; LAMMPS seeds are positive 32-bit ints.
    let seed_max = i32::MAX as u64 - 1;
    if p.seed == 0 || p.seed > seed_max {
        return Err(ParamError::SeedOutOfRange {
            seed: p.seed,
            max: seed_max,
        });
    }
    if p.configs == 0 {
        return Err(ParamError::NoConfigs { configs: p.configs });
    }
    if p.restart_every == Some(0) {
        return Err(ParamError::ZeroRestartEvery { every: 0 });
    }
    check_atom_columns(&p.atom_columns)?;

    Ok(())
}

/// The steps between frames: the strain between them (default 1/Ly) over rate * dt,
/// rounded, at least 1 and within a LAMMPS dump's 32-bit `every`.
fn steps_between_frames(p: &RunParams, box_side: f64) -> Result<u64, ParamError> {
    let per_step = p.rate * p.dt;
    let strain_between_wanted = p.strain_between.unwrap_or(1.0 / box_side);
    if !(strain_between_wanted > 0.0 && strain_between_wanted.is_finite()) {
        return Err(ParamError::NotPositive {
            name: "strain-between",
            value: strain_between_wanted,
        });
    }
    let steps_between = (strain_between_wanted / per_step).round();
    if steps_between < 1.0 {
        return Err(ParamError::StrainBetweenTooSmall {
            strain: strain_between_wanted,
            per_step,
        });
    }
    // a dump's `every` is a 32-bit int in LAMMPS (a timestep a 64-bit one)
    let every_max = i32::MAX as u64;
    if steps_between > every_max as f64 {
        return Err(ParamError::StepOverflow {
            name: if p.strain_between.is_some() { "strain-between" } else { "rate" },
            value: if p.strain_between.is_some() {
                crate::number::fmt_f64(strain_between_wanted)
            } else {
                crate::number::fmt_f64(p.rate)
            },
            detail: format!(
                "a strain of {strain_between_wanted} between frames at rate*dt = {per_step:e} per step is {steps_between:e} steps between frames (raise --rate or --dt, or lower --strain-between)"
            ),
            limit: every_max,
        });
    }
    Ok(steps_between as u64)
}

/// The timesteps of the first frame (the first multiple of `steps_between` after the
/// discarded strain) and of the last, within LAMMPS' 64-bit timestep.
fn frame_steps(p: &RunParams, steps_between: u64) -> Result<(u64, u64), ParamError> {
    let per_step = p.rate * p.dt;
    let step_max = i64::MAX as u64;
    let discard_steps = (p.strain_discard / per_step).ceil();
    if discard_steps > step_max as f64 {
        return Err(ParamError::StepOverflow {
            name: "strain-discard",
            value: crate::number::fmt_f64(p.strain_discard),
            detail: format!("discarding that strain takes {discard_steps:e} steps"),
            limit: step_max,
        });
    }
    let discard_steps = discard_steps as u64;
    let first_frame_step = discard_steps.div_ceil(steps_between) * steps_between;
    let last_frame_step = (p.configs - 1)
        .checked_mul(steps_between)
        .and_then(|s| s.checked_add(first_frame_step))
        .filter(|&s| s <= step_max)
        .ok_or_else(|| ParamError::StepOverflow {
            name: "configs",
            value: p.configs.to_string(),
            detail: format!(
                "{} frames {steps_between} steps apart from step {first_frame_step} end beyond the largest timestep",
                p.configs
            ),
            limit: step_max,
        })?;
    Ok((first_frame_step, last_frame_step))
}

fn check_atom_columns(columns: &[String]) -> Result<(), ParamError> {
    for c in columns {
        if !ATOM_COLUMNS_ALLOWED.contains(&c.as_str()) {
            return Err(ParamError::UnknownAtomColumn {
                name: c.clone(),
                allowed: ATOM_COLUMNS_ALLOWED.join(" "),
            });
        }
    }
    for needed in ["id", "radius", "x", "y"] {
        if !columns.iter().any(|c| c == needed) {
            return Err(ParamError::MissingAtomColumn {
                got: columns.join(" "),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> RunParams {
        RunParams {
            configs: 10,
            ..RunParams::paper(2048, 1e-3, 7)
        }
    }

    #[test]
    fn paper_parameters_plan_the_box_from_phi() {
        let plan = plan(&base()).expect("paper parameters are valid");
        assert_eq!((plan.n_small, plan.n_large), (1024, 1024));
        let area = 1024.0 * PI * (0.25 + 0.49);
        assert!((area / (plan.box_side * plan.box_side) - 0.86).abs() < 1e-14);
        // default strain between frames: 1/Ly, rounded to whole steps
        let wanted = 1.0 / plan.box_side;
        assert!((plan.strain_between - wanted).abs() <= 0.5 * 1e-3 * 0.05);
        assert_eq!(plan.first_frame_step % plan.steps_between, 0);
        assert!(plan.first_frame_step as f64 * 1e-3 * 0.05 >= 1.0);
        assert_eq!(plan.frames(), 10);
        assert_eq!(plan.frame_steps().count(), 10);
        assert_eq!(plan.restart_every_steps % plan.steps_between, 0);
    }

    #[test]
    fn stability_limit_is_near_the_measured_failure() {
        // SPEC §1: dt = 0.05 stable, above ~0.5 it fails.
        let limit = stability_limit(1.0);
        assert!((limit - 0.5117).abs() < 1e-3, "{limit}");
        assert!(stability_limit(1.5) < limit);
    }

    #[test]
    fn bad_parameters_are_named() {
        let cases: Vec<(RunParams, &str)> = vec![
            (RunParams { phi: 1.0, ..base() }, "--phi"),
            (RunParams { phi: 0.0, ..base() }, "--phi"),
            (
                RunParams {
                    phi: f64::NAN,
                    ..base()
                },
                "--phi",
            ),
            (
                RunParams {
                    n_particles: 2049,
                    ..base()
                },
                "even",
            ),
            (
                RunParams {
                    n_particles: 16,
                    ..base()
                },
                "too few",
            ),
            (
                RunParams {
                    rate: 0.0,
                    ..base()
                },
                "--rate",
            ),
            (
                RunParams {
                    rate: -1e-3,
                    ..base()
                },
                "--rate",
            ),
            (RunParams { dt: 0.52, ..base() }, "stability limit"),
            (RunParams { dt: 0.0, ..base() }, "--dt"),
            (
                RunParams {
                    kn: 1.5,
                    dt: 0.45,
                    ..base()
                },
                "stability limit",
            ),
            (RunParams { seed: 0, ..base() }, "--seed"),
            // issue 13: these exited 0 with an overflowed step plan
            (
                RunParams {
                    rate: 1e-300,
                    ..base()
                },
                "--rate 1e-300: the step plan overflows",
            ),
            (
                RunParams {
                    configs: u64::MAX,
                    ..base()
                },
                "--configs 18446744073709551615: the step plan overflows",
            ),
            (
                RunParams {
                    strain_discard: 1e300,
                    ..base()
                },
                "--strain-discard",
            ),
            (
                RunParams {
                    configs: 0,
                    ..base()
                },
                "--configs",
            ),
            (
                RunParams {
                    strain_between: Some(1e-7),
                    ..base()
                },
                "shorter than one step",
            ),
            (
                RunParams {
                    strain_discard: -1.0,
                    ..base()
                },
                "--strain-discard",
            ),
            (
                RunParams {
                    atom_columns: vec!["id".into(), "q".into()],
                    ..base()
                },
                "\"q\"",
            ),
            (
                RunParams {
                    atom_columns: vec!["id".into(), "x".into(), "y".into()],
                    ..base()
                },
                "must include",
            ),
        ];
        for (params, needle) in cases {
            let err = plan(&params)
                .expect_err("invalid parameters must be rejected")
                .to_string();
            assert!(
                err.contains(needle),
                "error {err:?} should mention {needle:?}"
            );
        }
    }

    #[test]
    fn measured_speed_interpolates_and_clamps() {
        assert_eq!(measured_speed(256), 1.17e7);
        assert_eq!(measured_speed(8192), 9.0e6);
        assert_eq!(measured_speed(1 << 20), 3.2e6);
        let between = measured_speed(6000);
        assert!(between < 1.03e7 && between > 9.0e6, "{between}");
    }

    #[test]
    fn dt_just_below_the_limit_is_accepted() {
        assert!(plan(&RunParams { dt: 0.5, ..base() }).is_ok());
    }
}
