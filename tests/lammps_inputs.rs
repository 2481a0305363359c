//! `lammps_inputs/in.shear` is the one source of the deck: run by hand with `-var`
//! parameters it gives the same dumps as the `in.lmp` of `shearperc deck`, and its
//! own step plan is the one run.json records.

mod common;

use common::require_lmp;
use shearperc::simulation::deck::{deck_variables, write_run_dir};
use shearperc::simulation::params::{plan, Compression, RunParams};
use shearperc::simulation::runner::{run_dir, Launcher};
use std::path::{Path, PathBuf};
use std::process::Command;

fn template() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("lammps_inputs/in.shear")
}

/// `lmp -log none -var NAME VALUE ... -in lammps_inputs/in.shear` in `dir`.
fn run_template(dir: &Path, vars: &[(String, String)]) -> String {
    let mut cmd = Command::new("lmp");
    cmd.args(["-log", "none"]);
    for (name, value) in vars {
        cmd.args(["-var", name, value]);
    }
    let out = cmd
        .arg("-in")
        .arg(template())
        .current_dir(dir)
        .output()
        .expect("lmp starts");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(out.status.success(), "lmp failed:\n{text}");
    text
}

/// The run's variables as a LAMMPS user passes them (no shell quotes around values).
fn user_vars(params: &RunParams) -> Vec<(String, String)> {
    let plan = plan(params).unwrap();
    deck_variables(params, &plan)
        .into_iter()
        .map(|(name, value, _)| (name.to_string(), value.trim_matches('"').to_string()))
        .collect()
}

#[test]
fn the_template_run_by_hand_gives_the_dumps_of_shearperc_deck() {
    require_lmp();
    let params = RunParams {
        strain_discard: 0.05,
        strain_between: Some(0.01),
        configs: 4,
        compression: Compression::None,
        restart_every: Some(2),
        ..RunParams::paper(128, 1e-3, 41)
    };
    let generated = tempfile::tempdir().unwrap();
    write_run_dir(generated.path(), &params, "lmp", false).unwrap();
    run_dir(generated.path(), &Launcher::default()).expect("the generated deck runs");
    let by_hand = tempfile::tempdir().unwrap();
    run_template(by_hand.path(), &user_vars(&params));
    assert!(by_hand.path().join("ASSEMBLED").is_file());
    for dump in ["atoms.dump", "pairs.dump"] {
        let a = std::fs::read(generated.path().join(dump)).unwrap();
        let b = std::fs::read(by_hand.path().join(dump)).unwrap();
        assert!(a.len() > 1000, "{dump} has frames");
        assert!(
            a == b,
            "{dump} differs between in.lmp and in.shear -var ..."
        );
    }
    // the deck is the template verbatim after the run's variables
    let deck = std::fs::read_to_string(generated.path().join("in.lmp")).unwrap();
    let text = std::fs::read_to_string(template()).unwrap();
    assert!(
        deck.ends_with(&text),
        "in.lmp embeds lammps_inputs/in.shear verbatim"
    );
}

#[test]
fn the_template_plans_the_steps_run_json_records() {
    require_lmp();
    let cases = [
        RunParams::paper(2048, 1e-3, 1),
        RunParams::paper(65536, 1e-6, 3),
        RunParams::paper(16384, 4e-4, 5),
        RunParams {
            strain_between: Some(0.003),
            restart_every: Some(7),
            ..RunParams::paper(4096, 2e-5, 9)
        },
        RunParams {
            strain_discard: 0.0,
            configs: 1,
            ..RunParams::paper(64, 1e-3, 11)
        },
        RunParams {
            phi: 0.865,
            kn: 1.5,
            dt: 0.02,
            ..RunParams::paper(32768, 5e-5, 13)
        },
        RunParams {
            strain_discard: 0.05,
            strain_between: Some(0.01),
            configs: 3,
            ..RunParams::paper(96, 1e-3, 15)
        },
    ];
    let dir = tempfile::tempdir().unwrap();
    for params in cases {
        let plan = plan(&params).unwrap();
        let mut vars = user_vars(&params);
        vars.push(("plan_only".into(), "1".into()));
        let out = run_template(dir.path(), &vars);
        let line = out
            .lines()
            .find(|l| l.starts_with("plan: "))
            .expect("the template prints its plan");
        let words: Vec<&str> = line.split_whitespace().collect();
        let value = |key: &str| -> &str {
            let i = words.iter().position(|w| *w == key).unwrap();
            words[i + 1]
        };
        let n = params.n_particles;
        let int = |key: &str| value(key).parse::<u64>().unwrap();
        assert_eq!(int("n_small"), plan.n_small, "N = {n}");
        assert_eq!(int("n_large"), plan.n_large, "N = {n}");
        assert_eq!(
            value("box_side").parse::<f64>().unwrap(),
            plan.box_side,
            "N = {n}: box side to the last bit"
        );
        assert_eq!(int("steps_between"), plan.steps_between, "N = {n}");
        assert_eq!(int("first_frame"), plan.first_frame_step, "N = {n}");
        assert_eq!(int("last_frame"), plan.last_frame_step, "N = {n}");
        assert_eq!(
            int("restart_every_steps"),
            plan.restart_every_steps,
            "N = {n}"
        );
    }
}
