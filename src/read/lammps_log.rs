//! LAMMPS' own account of a run's cost: the `Loop time of T on P procs for S steps
//! with N atoms` line it prints after every `run`, and the `C% CPU use` line after
//! that. What the campaign cost (the campaign report) and what is left of it
//! (`shearperc check`) are read from these.

/// Atom-steps and core-seconds of the `Loop time` lines of one LAMMPS log.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeasuredCost {
    /// Sum of steps x atoms.
    pub atom_steps: f64,
    /// Sum of loop wall time x processes.
    pub core_seconds: f64,
}

impl MeasuredCost {
    /// Atom-steps per core-second (None without a measured second).
    pub fn speed(&self) -> Option<f64> {
        (self.core_seconds > 0.0 && self.atom_steps > 0.0)
            .then(|| self.atom_steps / self.core_seconds)
    }

    pub(crate) fn add(&mut self, other: MeasuredCost) {
        self.atom_steps += other.atom_steps;
        self.core_seconds += other.core_seconds;
    }
}

/// One `Loop time of T on P procs ...` segment of a LAMMPS log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopSegment {
    /// Wall seconds of the loop, T.
    pub seconds: f64,
    /// MPI processes, P.
    pub procs: u32,
    /// Steps x atoms, when the line says `for S steps with N atoms`.
    pub atom_steps: Option<f64>,
    /// The `C% CPU use` LAMMPS prints within four lines after it (0 when it printed
    /// none, as after a 0-step run).
    pub cpu_percent: f64,
}

impl LoopSegment {
    /// CPU-seconds the segment used: T x P x C / 100.
    pub fn cpu_seconds(&self) -> f64 {
        self.wall_rank_seconds() * self.cpu_percent / 100.0
    }

    /// Wall seconds times ranks: T x P, what the segment held of the machine (above
    /// its CPU-seconds when it shared the cores with other work).
    pub fn wall_rank_seconds(&self) -> f64 {
        self.seconds * self.procs as f64
    }
}

/// `T on P procs for S steps with N atoms` after `Loop time of `: (T, P, S N).
fn loop_line(rest: &str) -> Option<(f64, u32, Option<f64>)> {
    let w: Vec<&str> = rest.split_whitespace().collect();
    if w.len() < 4 || w[1] != "on" || w[3] != "procs" {
        return None;
    }
    let (t, p) = (w[0].parse::<f64>().ok()?, w[2].parse::<u32>().ok()?);
    let atom_steps = (w.len() >= 10 && w[4] == "for" && w[6] == "steps" && w[9] == "atoms")
        .then(|| Some(w[5].parse::<f64>().ok()? * w[8].parse::<f64>().ok()?))
        .flatten();
    Some((t, p, atom_steps))
}

/// The `C` of a `C% CPU use ...` line.
fn cpu_use(line: &str) -> Option<f64> {
    let (c, _) = line.split_once("% CPU use")?;
    let digits = !c.is_empty() && c.chars().all(|ch| ch.is_ascii_digit() || ch == '.');
    digits.then(|| c.parse().ok()).flatten()
}

/// Every `Loop time` segment of a LAMMPS log's text, in order.
pub fn loop_segments(log: &str) -> Vec<LoopSegment> {
    let lines: Vec<&str> = log.lines().collect();
    let mut segments = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some((seconds, procs, atom_steps)) =
            line.strip_prefix("Loop time of ").and_then(loop_line)
        else {
            continue;
        };
        let cpu_percent = lines[i + 1..lines.len().min(i + 5)]
            .iter()
            .find_map(|l| cpu_use(l))
            .unwrap_or(0.0);
        segments.push(LoopSegment {
            seconds,
            procs,
            atom_steps,
            cpu_percent,
        });
    }
    segments
}

/// The cost measured in a LAMMPS log's text: every `Loop time of T on P procs for S
/// steps with N atoms` line.
pub fn measured_cost(log: &str) -> MeasuredCost {
    let mut cost = MeasuredCost::default();
    for s in loop_segments(log) {
        if let Some(atom_steps) = s.atom_steps {
            cost.atom_steps += atom_steps;
            cost.core_seconds += s.seconds * s.procs as f64;
        }
    }
    cost
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_lines_give_atom_steps_and_core_seconds() {
        let log = "Step Time\n 0 1\nLoop time of 2.5 on 2 procs for 1000 steps with 256 atoms\n\
                   \n99.9% CPU use with 2 MPI tasks\nLoop time of 1.5 on 1 procs for 400 steps with 256 atoms\n\
                   Loop time of x on 1 procs for 3 steps with 2 atoms\n";
        let c = measured_cost(log);
        assert_eq!(c.atom_steps, 1400.0 * 256.0);
        assert_eq!(c.core_seconds, 2.5 * 2.0 + 1.5);
        assert_eq!(measured_cost("no loops").speed(), None);
        // the CPU use follows its own loop; the second loop printed none
        let s = loop_segments(log);
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].cpu_percent, s[1].cpu_percent), (99.9, 0.0));
        assert_eq!(s[0].cpu_seconds(), 2.5 * 2.0 * 99.9 / 100.0);
        assert_eq!(s[1].atom_steps, Some(400.0 * 256.0));
    }
}
