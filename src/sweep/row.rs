//! The runs table's row: one run's grid point, replicate, seed, outcome and failure.

/// Why a run did not converge (the first that applies; see `run::judge`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Failure {
    /// Converged: no failure.
    None,
    /// The random start could not be drawn for this seed.
    NoStart,
    /// A robot's state stopped being finite.
    NonFinite,
    /// The least clearance fell below `criteria.min_clearance`.
    Collision,
    /// Not converged, and the communication graph split during the run.
    GraphSplit,
    /// Not converged, with a final error within twice the threshold.
    NearThreshold,
    /// Not converged, for no reason above.
    NotConverged,
}

impl Failure {
    pub const ALL: [Failure; 7] = [
        Failure::None,
        Failure::NoStart,
        Failure::NonFinite,
        Failure::Collision,
        Failure::GraphSplit,
        Failure::NearThreshold,
        Failure::NotConverged,
    ];

    /// The `failure` column's text (empty for a converged run).
    pub fn name(self) -> &'static str {
        match self {
            Failure::None => "",
            Failure::NoStart => "no_start",
            Failure::NonFinite => "non_finite",
            Failure::Collision => "collision",
            Failure::GraphSplit => "graph_split",
            Failure::NearThreshold => "near_threshold",
            Failure::NotConverged => "not_converged",
        }
    }

    pub fn from_name(s: &str) -> Option<Failure> {
        Failure::ALL.into_iter().find(|f| f.name() == s)
    }
}

/// What a run that started measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub converged_at: Option<f64>,
    pub formation_error: f64,
    pub max_abs_heading: f64,
    pub min_clearance: Option<f64>,
    pub collisions: u64,
    pub robot_collisions: u64,
    pub avoid_episodes: u64,
    pub connected_throughout: bool,
    pub max_components: u64,
    /// First talk time at which the graph had more than one component, s.
    pub first_disconnected_at: Option<f64>,
    /// Robot 1's θ̃, ṽ, X̃, Ỹ at the end.
    pub consensus: [f64; 4],
    pub digest: String,
}

/// One run.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub point: u32,
    pub replicate: u64,
    pub seed: u64,
    /// None when the run could not start.
    pub outcome: Option<Outcome>,
    pub failure: Failure,
    /// Wall-clock time of the run, ms (the only column that differs between two
    /// computations of the same run).
    pub wall_ms: f64,
}

impl Row {
    pub fn key(&self) -> (u32, u64) {
        (self.point, self.replicate)
    }
    pub fn converged(&self) -> bool {
        self.failure == Failure::None
    }
}
