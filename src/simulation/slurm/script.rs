//! The text of the job scripts: the #SBATCH header, the common body start, and the
//! analysis arrays.

use super::*;

/// Seconds before the walltime at which SLURM signals a simulation task to requeue.
pub const REQUEUE_SIGNAL_SECONDS: u64 = 300;

/// What differs between the analysis arrays of one group.
pub(crate) struct AnalysisScript<'a> {
    pub(crate) name: &'a str,
    pub(crate) n: u64,
    pub(crate) rate: f64,
    pub(crate) tasks: &'a [u64],
    pub(crate) time: String,
    /// Task k waits for simulation task k (aftercorr), else it has nothing to wait for.
    pub(crate) after_simulation: bool,
}

/// Writes `slurm_dir/NAME.sbatch`: per task, `shearperc-analyze RUN --partial
/// RUN/analysis.partial.h5` with the grid's analysis options, for a DONE run only;
/// with `--delete-dumps`, then `shearperc prune RUN`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_analysis_script(
    script: &AnalysisScript,
    slurm_dir: &Path,
    slurm_dir_absolute: &Path,
    grid: &ParameterGrid,
    run_dirs: &BTreeMap<u64, PathBuf>,
    analyzer: &Path,
    options: &SweepOptions,
) -> Result<PathBuf> {
    let header = ScriptHeader {
        job_name: format!("shearperc-{}", script.name),
        tasks: script.tasks.to_vec(),
        ntasks: 1,
        time: script.time.clone(),
        output: format!(
            "{}/logs/{}_%A_%a.out",
            slurm_dir_absolute.display(),
            script.name
        ),
        sbatch_options: options.sbatch_options.clone(),
    };
    let mut ana = header.render();
    let _ = writeln!(
        ana,
        "#SBATCH --kill-on-invalid-dep=yes\n# per-run analysis of N = {}, rate = {:e}{}",
        script.n,
        script.rate,
        if script.after_simulation {
            ": task k starts after simulation task k succeeded (aftercorr)"
        } else {
            ": DONE runs without a partial result"
        }
    );
    body_start(&mut ana, &grid.prologue.lines(), run_dirs);
    let options_text: Vec<String> = grid
        .analysis_options()
        .iter()
        .map(|o| shell_quote(o))
        .collect();
    let analyzer_q = shell_quote(&analyzer.display().to_string());
    // with --delete-dumps the dumps go once the partial is written and verified
    let analyze = match options.delete_dumps {
        false => format!(
            "exec {analyzer_q} \"$run\" --partial \"$run/analysis.partial.h5\" {}",
            options_text.join(" ")
        ),
        true => {
            let shearperc =
                std::env::current_exe().doing(|| "locating this shearperc executable".into())?;
            format!(
                "{analyzer_q} \"$run\" --partial \"$run/analysis.partial.h5\" {} || exit $?\n  exec {} prune \"$run\"",
                options_text.join(" "),
                shell_quote(&shearperc.display().to_string())
            )
        }
    };
    let _ = writeln!(
        ana,
        "\
if [ ! -e \"$run/DONE\" ]; then echo \"shearperc: $run is not DONE: nothing to analyze\" >&2; exit 1; fi
if {analyzer_q} --help | grep -q -- --partial; then
  {analyze}
else
  echo \"shearperc: this shearperc-analyze cannot write partial results (no --partial); the merge job analyzes the dumps\"
fi"
    );
    let path = slurm_dir.join(format!("{}.sbatch", script.name));
    fs::write(&path, &ana).doing(|| format!("writing {}", path.display()))?;
    Ok(path)
}

/// The `#SBATCH` lines every script starts with.
pub(crate) struct ScriptHeader {
    pub(crate) job_name: String,
    pub(crate) tasks: Vec<u64>,
    pub(crate) ntasks: u32,
    pub(crate) time: String,
    pub(crate) output: String,
    pub(crate) sbatch_options: Vec<String>,
}

impl ScriptHeader {
    pub(crate) fn render(&self) -> String {
        let mut s = String::from("#!/bin/bash\n# written by shearperc sweep\n");
        let _ = writeln!(s, "#SBATCH --job-name={}", self.job_name);
        if !self.tasks.is_empty() {
            let list: Vec<String> = self.tasks.iter().map(u64::to_string).collect();
            let _ = writeln!(s, "#SBATCH --array={}", list.join(","));
        }
        let _ = writeln!(s, "#SBATCH --ntasks={}", self.ntasks);
        let _ = writeln!(s, "#SBATCH --cpus-per-task=1");
        let _ = writeln!(s, "#SBATCH --time={}", self.time);
        let _ = writeln!(s, "#SBATCH --output={}", self.output);
        for option in &self.sbatch_options {
            let _ = writeln!(s, "#SBATCH {option}");
        }
        s
    }
}

/// `set -u`, the grid's prologue, and `run` = this task's run directory.
pub(crate) fn body_start(s: &mut String, prologue: &[String], runs: &BTreeMap<u64, PathBuf>) {
    let _ = writeln!(s, "set -uo pipefail");
    if !prologue.is_empty() {
        let _ = writeln!(s, "# prologue (the grid file's \"prologue\")");
        for line in prologue {
            let _ = writeln!(s, "{line}");
        }
    }
    if runs.is_empty() {
        return;
    }
    let _ = writeln!(s, "declare -A runs=(");
    for (k, dir) in runs {
        let _ = writeln!(s, "  [{k}]={}", shell_quote(&dir.display().to_string()));
    }
    let _ = writeln!(s, ")");
    let _ = writeln!(s, "run=\"${{runs[$SLURM_ARRAY_TASK_ID]}}\"");
    let _ = writeln!(
        s,
        "echo \"shearperc: $run: task ${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}} (job $SLURM_JOB_ID) on $(hostname) at $(date -u +%FT%TZ)\""
    );
}
