//! `curves.csv`: one row per (group, f_t) with the SPEC §7 columns, their errors and
//! provenance, and with `--rigidity` the rigid-cluster twins. The one writer; the
//! file's data are [`GroupCurves`] (read back from results.h5, never from this CSV).

use crate::number::{fmt_f64, fmt_opt};
use crate::reduce::curves::GroupCurves;

/// The columns of `curves.csv` (SPEC §7 plus errors and provenance).
pub const CURVES_COLUMNS: &str = "n_particles,rate,phi,kn,f_t,frames,runs,P_s,R_x,R_y,R_both,P_inf,P_max,chi,P_s_err,R_x_err,R_y_err,R_both_err,P_inf_err,P_max_err,chi_err,chi_ns,chi_ns_err";

// chi_ns (chi without isolated nodes, issue 11) is nan for groups holding runs
// analyzed before it was measured (older partials).

/// The extra columns of `curves.csv` with `--rigidity` (SPEC §7).
pub const RIGID_COLUMNS: &str = "rigid_P_s,rigid_P_inf,rigid_P_max,rigid_chi,rigid_P_s_err,rigid_P_inf_err,rigid_P_max_err,rigid_chi_err";

/// `curves.csv` text: one row per (group, f_t); with `rigid` (index-aligned with
/// `groups`), the rigid-cluster twins of P_s, P_inf, P_max, chi follow.
pub fn curves_csv(groups: &[GroupCurves], rigid: Option<&[GroupCurves]>) -> String {
    let mut out = String::from(CURVES_COLUMNS);
    if rigid.is_some() {
        out.push(',');
        out.push_str(RIGID_COLUMNS);
    }
    out.push('\n');
    for (gi, g) in groups.iter().enumerate() {
        let rigid_curves = rigid.map(|r| (r[gi].means(), r[gi].errors()));
        let m = g.means();
        let e = g.errors();
        let frames = g.frames();
        for (k, &t) in g.thresholds.iter().enumerate() {
            let vals = [
                m.p_s[k],
                m.r_x[k],
                m.r_y[k],
                m.r_both[k],
                m.p_inf[k],
                m.p_max[k],
                m.chi[k],
                e.p_s[k],
                e.r_x[k],
                e.r_y[k],
                e.r_both[k],
                e.p_inf[k],
                e.p_max[k],
                e.chi[k],
                m.chi_ns[k],
                e.chi_ns[k],
            ];
            let row: Vec<String> = [
                g.key.n_particles.to_string(),
                fmt_opt(g.key.rate),
                fmt_opt(g.key.phi),
                fmt_opt(g.key.kn),
                fmt_f64(t),
                frames.to_string(),
                g.runs.len().to_string(),
            ]
            .into_iter()
            .chain(vals.iter().map(|&v| fmt_f64(v)))
            .collect();
            out.push_str(&row.join(","));
            if let Some((rm, re)) = &rigid_curves {
                for v in [
                    rm.p_s[k],
                    rm.p_inf[k],
                    rm.p_max[k],
                    rm.chi[k],
                    re.p_s[k],
                    re.p_inf[k],
                    re.p_max[k],
                    re.chi[k],
                ] {
                    out.push(',');
                    out.push_str(&fmt_f64(v));
                }
            }
            out.push('\n');
        }
    }
    out
}
