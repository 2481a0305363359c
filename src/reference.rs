//! Reference values the analysis is compared with, in one place (SPEC §5-6): the
//! exactly known exponents of 2D random (connectivity) percolation, the
//! rigidity-percolation exponents of Jacobs & Thorpe, and the paper's own results
//! (Dashti et al.). Fits, figures, REPORT.md and the lattice checks all read them
//! from here; none types a literal of its own.

/// Exact 2D random (connectivity) percolation, and the square lattice's threshold.
pub mod random_percolation {
    /// f_c of square-lattice bond percolation with U(0,1) forces (p_c = 1/2).
    pub const F_C_SQUARE: f64 = 0.5;
    /// Correlation-length exponent nu = 4/3.
    pub const NU: f64 = 4.0 / 3.0;
    /// Order-parameter exponent beta = 5/36.
    pub const BETA: f64 = 5.0 / 36.0;
    /// Susceptibility exponent gamma = 43/18.
    pub const GAMMA: f64 = 43.0 / 18.0;
    /// beta/nu = (5/36) / (4/3) = 5/48.
    pub const BETA_OVER_NU: f64 = 5.0 / 48.0;
    /// gamma/nu = (43/18) / (4/3) = 43/24.
    pub const GAMMA_OVER_NU: f64 = 43.0 / 24.0;
    /// Fractal dimension of the incipient spanning cluster d_f = 91/48.
    pub const D_F: f64 = 91.0 / 48.0;
}

/// Rigidity-percolation exponents of the bond-diluted generic triangular lattice
/// (Jacobs & Thorpe 1995, with gamma and eta from hyperscaling), as `(value, error)`.
pub mod rigidity_percolation {
    /// nu_RP.
    pub const NU: (f64, f64) = (1.21, 0.06);
    /// beta_RP.
    pub const BETA: (f64, f64) = (0.18, 0.02);
    /// gamma_RP.
    pub const GAMMA: (f64, f64) = (2.06, 0.08);
    /// eta_RP.
    pub const ETA: (f64, f64) = (0.30, 0.02);
    /// The same as a named table (REPORT.md): nu, beta, gamma, eta.
    pub const TABLE: [(&str, f64, f64); 4] = [
        ("nu", NU.0, NU.1),
        ("beta", BETA.0, BETA.1),
        ("gamma", GAMMA.0, GAMMA.1),
        ("eta", ETA.0, ETA.1),
    ];
}

/// The paper's own results (Dashti et al.).
pub mod paper {
    use super::rigidity_percolation as rp;

    /// Exponents the paper reports at rate 1e-6 (Fig. 2): nu, beta, gamma with errors.
    pub const AT_1E6: [(&str, f64, f64); 3] = [
        ("nu", 1.21, 0.01),
        ("beta", 0.20, 0.04),
        ("gamma", 2.15, 0.03),
    ];
    /// The paper's rate law: nu - nu_RP = a x^b, gamma - gamma_RP = a' x^b,
    /// x = (rate - rc)/rc. Amplitude a.
    pub const A: f64 = 0.027;
    /// Exponent b of the law.
    pub const B: f64 = 0.73;
    /// Amplitude a' of gamma's law.
    pub const A_PRIME: f64 = 0.046;
    /// Crossover rate rc (1/tau0).
    pub const RC: f64 = 1e-5;
    /// The range of shear rates the paper simulated (1/tau0): its law is drawn there only.
    pub const RATES: (f64, f64) = (1e-6, 1e-3);

    /// nu and gamma the paper's fitted law gives at `rate` (RP values below rc).
    pub fn law_at(rate: f64) -> (f64, f64) {
        if rate <= RC {
            return (rp::NU.0, rp::GAMMA.0);
        }
        let x = ((rate - RC) / RC).powf(B);
        (rp::NU.0 + A * x, rp::GAMMA.0 + A_PRIME * x)
    }
}
