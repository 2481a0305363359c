//! Progress of a running deck: where LAMMPS is (the step of the last thermo line the
//! deck wrote to `log.lammps`, once per frame interval while it shears), against the
//! plan (the last frame's step), with the frame reached and an ETA from the measured
//! speed. On a terminal a bar per run (several runs of a local sweep share one
//! `MultiProgress`); elsewhere (a log, CI, a SLURM job) one line per minute.

use super::params::RunPlan;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The step of the last thermo line in the tail of `log` (the deck's `thermo_style
/// custom step time cpu ke press pxy xy`: seven numbers, the first an integer).
pub fn last_thermo_step(log: &Path) -> Option<u64> {
    let mut f = std::fs::File::open(log).ok()?;
    let len = f.metadata().ok()?.len();
    f.seek(SeekFrom::Start(len.saturating_sub(16 << 10))).ok()?;
    let mut tail = Vec::new();
    f.read_to_end(&mut tail).ok()?;
    let text = String::from_utf8_lossy(&tail);
    text.lines().rev().find_map(|line| {
        let words: Vec<&str> = line.split_whitespace().collect();
        (words.len() == 7 && words[1..].iter().all(|w| w.parse::<f64>().is_ok()))
            .then(|| words[0].parse::<u64>().ok())
            .flatten()
    })
}

/// "1 h 05 min", "4 min 10 s", "12 s".
pub fn duration_words(d: Duration) -> String {
    let s = d.as_secs();
    match s {
        0..=59 => format!("{s} s"),
        60..=3599 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, (s % 3600) / 60),
    }
}

/// Frames of the plan written once the run reached `step` (frames are at
/// first + k * between, k = 0..).
pub fn frames_reached(plan: &RunPlan, step: u64) -> u64 {
    if step < plan.first_frame_step || plan.steps_between == 0 {
        0
    } else {
        let planned = (plan.last_frame_step - plan.first_frame_step) / plan.steps_between + 1;
        ((step - plan.first_frame_step) / plan.steps_between + 1).min(planned)
    }
}

fn bars() -> &'static MultiProgress {
    static BARS: std::sync::OnceLock<MultiProgress> = std::sync::OnceLock::new();
    BARS.get_or_init(|| MultiProgress::with_draw_target(ProgressDrawTarget::stderr()))
}

/// The progress of one run.
pub struct RunProgress {
    dir: PathBuf,
    plan: RunPlan,
    bar: Option<ProgressBar>,
    start: Instant,
    start_step: Option<u64>,
    last_line: Instant,
}

impl RunProgress {
    /// Report on the run in `dir` (a bar when stderr is a terminal and not CI).
    pub fn new(dir: &Path, plan: &RunPlan) -> RunProgress {
        let terminal = std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
        let bar = terminal.then(|| {
            let b = bars().add(ProgressBar::new(plan.last_frame_step));
            b.set_style(
                ProgressStyle::with_template("{prefix} [{bar:30}] {msg}")
                    .expect("a valid template")
                    .progress_chars("=> "),
            );
            b.set_prefix(dir.display().to_string());
            b
        });
        RunProgress {
            dir: dir.to_path_buf(),
            plan: plan.clone(),
            bar,
            start: Instant::now(),
            start_step: None,
            last_line: Instant::now(),
        }
    }

    /// Read where the run is and report it (the bar always, a line once a minute).
    pub fn update(&mut self) {
        let Some(step) = last_thermo_step(&self.dir.join("log.lammps")) else {
            return;
        };
        let start_step = *self.start_step.get_or_insert(step);
        let planned = frames_reached(&self.plan, self.plan.last_frame_step);
        let frames = frames_reached(&self.plan, step);
        let elapsed = self.start.elapsed().as_secs_f64();
        let speed = (step.saturating_sub(start_step)) as f64 / elapsed.max(1e-9);
        let eta = (speed > 0.0).then(|| {
            Duration::from_secs_f64(self.plan.last_frame_step.saturating_sub(step) as f64 / speed)
        });
        let stage = if step < self.plan.first_frame_step {
            format!(
                "shearing to the first frame, step {step}/{}",
                self.plan.first_frame_step
            )
        } else {
            format!("frame {frames}/{planned}")
        };
        let eta = eta.map_or("ETA unknown yet".to_string(), |d| {
            format!("ETA {}", duration_words(d))
        });
        let msg = format!("{stage}, {speed:.0} steps/s, {eta}");
        match &self.bar {
            Some(bar) => {
                bar.set_position(step);
                bar.set_message(msg);
            }
            None if self.last_line.elapsed() >= Duration::from_secs(60) => {
                eprintln!("{}: {msg}", self.dir.display());
                self.last_line = Instant::now();
            }
            None => {}
        }
    }
}

impl Drop for RunProgress {
    fn drop(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_last_thermo_line_gives_the_step() {
        let dir = tempfile::tempdir().unwrap();
        let log = dir.path().join("log.lammps");
        std::fs::write(
            &log,
            "Step Time CPU KinEng Press Pxy Xy \n       0          120            0 0.00011047706  0.019474087 0.00054330018            0 \n   38014       2020.7     9.224008 0.0002144867 0.0078258948 -0.00044184324    1.0000118 \nLoop time of 9.2 on 1 procs for 38014 steps with 2048 atoms\n",
        )
        .unwrap();
        assert_eq!(last_thermo_step(&log), Some(38014));
        assert_eq!(last_thermo_step(&dir.path().join("none")), None);
    }

    #[test]
    fn frames_and_durations_in_words() {
        let plan = RunPlan {
            first_frame_step: 1000,
            last_frame_step: 1900,
            steps_between: 100,
            ..RunPlan::default()
        };
        assert_eq!(frames_reached(&plan, 999), 0);
        assert_eq!(frames_reached(&plan, 1000), 1);
        assert_eq!(frames_reached(&plan, 1450), 5);
        assert_eq!(frames_reached(&plan, 5000), 10);
        assert_eq!(duration_words(Duration::from_secs(12)), "12 s");
        assert_eq!(duration_words(Duration::from_secs(250)), "4 min 10 s");
        assert_eq!(duration_words(Duration::from_secs(3900)), "1 h 05 min");
    }
}
