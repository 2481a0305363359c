//! Force thresholds: their unit (SPEC §4, §7) and their grid (given as `--thresholds`,
//! or chosen from the first spanning forces of pilot frames).

use crate::error::{Error, Result};

/// The unit of force thresholds (SPEC §4, §7).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum ThresholdUnit {
    /// Absolute f_t in Kn d0, the paper's.
    #[default]
    #[serde(rename = "force")]
    Force,
    /// f_t in units of each frame's mean contact force (over contacts with f > 0), as
    /// Ostojic et al. and Pathak et al.
    #[serde(rename = "mean-force")]
    MeanForce,
    /// q, the fraction of each frame's bonds (contacts with f > 0) kept, the strongest
    /// first: the analogue of the bond occupation p, so P_s rises with q and a square
    /// lattice has q_c = 1/2. Blind to any monotone change of a frame's forces, its
    /// scale included (SPEC §4's rank unit). The sweep itself keeps bonds from a
    /// threshold down ([`ThresholdUnit::sweep_threshold`]).
    #[serde(rename = "rank")]
    Rank,
}

impl ThresholdUnit {
    /// The name used on the command line and in files.
    pub fn as_str(self) -> &'static str {
        match self {
            ThresholdUnit::Force => "force",
            ThresholdUnit::MeanForce => "mean-force",
            ThresholdUnit::Rank => "rank",
        }
    }

    /// The threshold the sweep uses for the user's `value` in this unit. The sweep
    /// keeps a bond when its value is at least the threshold; in the force units that
    /// is the user's f_t itself, and in the rank unit, whose bonds carry `1 - (k + 1)/B`
    /// ([`crate::frame::to_rank_unit`]), it is `1 - q`. Its own inverse.
    pub fn sweep_threshold(self, value: f64) -> f64 {
        match self {
            ThresholdUnit::Force | ThresholdUnit::MeanForce => value,
            ThresholdUnit::Rank => 1.0 - value,
        }
    }

    /// The user's value of a threshold of the sweep (the inverse of
    /// [`ThresholdUnit::sweep_threshold`], which is its own inverse).
    pub fn user_threshold(self, sweep: f64) -> f64 {
        self.sweep_threshold(sweep)
    }

    /// Does a frame span at user thresholds above its first spanning one (the rank
    /// unit: P_s rises with q), rather than below (the force units: P_s falls with
    /// f_t)?
    pub fn spans_above(self) -> bool {
        self == ThresholdUnit::Rank
    }
}

impl std::str::FromStr for ThresholdUnit {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<ThresholdUnit, String> {
        match s {
            "force" => Ok(ThresholdUnit::Force),
            "mean-force" => Ok(ThresholdUnit::MeanForce),
            "rank" => Ok(ThresholdUnit::Rank),
            other => Err(format!(
                "--threshold-unit {other:?}: expected force (absolute f_t, Kn d0), mean-force (f_t / the frame's mean contact force) or rank (q = the fraction of the frame's bonds kept, strongest first)"
            )),
        }
    }
}

/// Choose a threshold grid around the transition from the first spanning forces
/// f* of pilot frames: P_s(f_t) is the survival function of f*, so a grid from
/// below the smallest f* to above the largest covers the whole rise of every
/// P_s curve. The grid spans [min f* - w/2, max f* + w/2] with w = max - min,
/// clipped at 0, with `count` points.
pub fn grid_from_first_spanning(forces: &[f64], count: usize) -> Result<Vec<f64>> {
    let finite: Vec<f64> = forces.iter().copied().filter(|f| f.is_finite()).collect();
    if finite.is_empty() {
        return Err(Error::Invalid(
            "no pilot frame ever spans, so no threshold grid can be chosen: pass --thresholds"
                .into(),
        ));
    }
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let w = (hi - lo).max(1e-3 * hi.abs().max(1e-12));
    let (a, b) = ((lo - 0.5 * w).max(0.0), hi + 0.5 * w);
    Ok(linspace(a, b, count.max(2)))
}

/// `count` evenly spaced points from `a` to `b` inclusive.
pub fn linspace(a: f64, b: f64, count: usize) -> Vec<f64> {
    if count == 1 {
        return vec![a];
    }
    (0..count)
        .map(|k| a + (b - a) * k as f64 / (count - 1) as f64)
        .collect()
}

/// Most thresholds of one grid: every frame's curves hold one value per threshold, so a
/// larger grid is a typo (e.g. `lin:0:1:1000000000`) rather than a wish.
pub const MAX_THRESHOLDS: usize = 100_000;

/// Parse `--thresholds`: `T1,T2,...` or `lin:START:STOP:COUNT`; returned ascending.
pub fn parse_thresholds(spec: &str) -> Result<Vec<f64>> {
    let bad = |m: String| {
        Error::Invalid(format!(
            "--thresholds '{spec}': {m} (expected T1,T2,... or lin:START:STOP:COUNT)"
        ))
    };
    let mut t = if let Some(rest) = spec.strip_prefix("lin:") {
        let parts: Vec<&str> = rest.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("lin needs START:STOP:COUNT".into()));
        }
        let a: f64 = parts[0]
            .trim()
            .parse()
            .map_err(|_| bad(format!("START '{}' is not a number", parts[0])))?;
        let b: f64 = parts[1]
            .trim()
            .parse()
            .map_err(|_| bad(format!("STOP '{}' is not a number", parts[1])))?;
        let n: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| bad(format!("COUNT '{}' is not a whole number", parts[2])))?;
        if n == 0 {
            return Err(bad("COUNT must be at least 1".into()));
        }
        if n > MAX_THRESHOLDS {
            return Err(bad(format!(
                "COUNT {n} is above the limit of {MAX_THRESHOLDS}"
            )));
        }
        linspace(a, b, n)
    } else {
        spec.split(',')
            .map(|s| {
                s.trim()
                    .parse::<f64>()
                    .map_err(|_| bad(format!("'{s}' is not a number")))
            })
            .collect::<Result<Vec<f64>>>()?
    };
    if t.iter().any(|v| !v.is_finite()) {
        return Err(bad("thresholds must be finite".into()));
    }
    if t.len() > MAX_THRESHOLDS {
        return Err(bad(format!(
            "{} thresholds are above the limit of {MAX_THRESHOLDS}",
            t.len()
        )));
    }
    t.sort_by(f64::total_cmp);
    t.dedup();
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_specs() {
        assert_eq!(
            parse_thresholds("0.3, 0.1,0.2").unwrap(),
            vec![0.1, 0.2, 0.3]
        );
        assert_eq!(parse_thresholds("lin:0:1:3").unwrap(), vec![0.0, 0.5, 1.0]);
        assert!(parse_thresholds("lin:0:1").is_err());
        assert!(parse_thresholds("a,b")
            .unwrap_err()
            .to_string()
            .contains("'a'"));
        assert!(parse_thresholds("lin:0:1:0").is_err());
        // a grid too large to hold is refused before anything is allocated (issue 13)
        let e = parse_thresholds("lin:0:1:1000000000")
            .unwrap_err()
            .to_string();
        assert!(e.contains("1000000000") && e.contains("limit"), "{e}");
        assert_eq!(parse_thresholds("-5,-1").unwrap(), vec![-5.0, -1.0]);
    }

    #[test]
    fn grid_brackets_pilot_forces() {
        let g = grid_from_first_spanning(&[1.0, 2.0, 1.5], 5).unwrap();
        assert_eq!(g, vec![0.5, 1.0, 1.5, 2.0, 2.5]);
        assert!(grid_from_first_spanning(&[], 5).is_err());
    }
}
