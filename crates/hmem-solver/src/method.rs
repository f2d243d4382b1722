//! How a history or a sweep is computed: hmem's default or the paper's own procedure. One
//! enum for both, so that a scene's `time.method` means the same thing everywhere.

/// The numerical method of a history (and of the equilibria of a sweep).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// hmem's default: Newton on the meridian equations in R (`Problem::solver`: collocation
    /// or shooting); for histories adaptive in time and spectral in R
    /// ([`mod@crate::history`]).
    Adaptive,
    /// The paper's procedure (its Fig. 4; `paper.rs`): secant shooting with RK4 on a
    /// fixed uniform grid of `radial_steps` intervals and, in a history, the improved Euler
    /// method with a fixed `time_step` (a sweep's equilibria have no time and ignore it).
    Paper { time_step: f64, radial_steps: usize },
}

impl Method {
    /// The names accepted for `time.method`, canonical first; `qu2024` is an alias of
    /// `paper` kept so that older scenes still run.
    pub const NAMES: [&'static str; 3] = ["adaptive", "paper", "qu2024"];

    /// The canonical name, as written in results.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Adaptive => "adaptive",
            Self::Paper { .. } => "paper",
        }
    }

    /// Whether `name` names the paper's procedure (`paper`, or its alias `qu2024`).
    pub fn is_paper_name(name: &str) -> bool {
        name == "paper" || name == "qu2024"
    }
}
