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
    /// A robot crashed (contact model `stop`).
    Crash,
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
    /// Every failure: `None`, then the others in the order they are checked.
    pub const ALL: [Failure; 8] = [
        Failure::None,
        Failure::NoStart,
        Failure::NonFinite,
        Failure::Crash,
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
            Failure::Crash => "crash",
            Failure::Collision => "collision",
            Failure::GraphSplit => "graph_split",
            Failure::NearThreshold => "near_threshold",
            Failure::NotConverged => "not_converged",
        }
    }

    /// The failure whose `failure` column text is `s` (the empty text is
    /// `Failure::None`); None if no failure has that name.
    pub fn from_name(s: &str) -> Option<Failure> {
        Failure::ALL.into_iter().find(|f| f.name() == s)
    }
}

/// What a run that started measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The summary's `formation_converged_at` at the criteria's threshold, s; None if
    /// never.
    pub converged_at: Option<f64>,
    /// Formation error at the end, m.
    pub formation_error: f64,
    /// max_i |θ_i| at the end, rad.
    pub max_abs_heading: f64,
    /// Least clearance, robot centre to obstacle boundary, m; None when there are no
    /// obstacles or none ever came within reach of a robot.
    pub min_clearance: Option<f64>,
    /// Times a robot body touched an obstacle.
    pub collisions: u64,
    /// Times two robots came closer than 2 body radii.
    pub robot_collisions: u64,
    /// FORM → AVOID switches, all robots together.
    pub avoid_episodes: u64,
    /// Distinct robot pairs that ever came closer than 2 body radii.
    pub robot_pairs_in_contact: u64,
    /// Robots that crashed (contact model `stop`).
    pub crashed: u64,
    /// The summary's `faults.recovered_at`, s: when the formation was back after the
    /// failure (None without a failure, or when it never was).
    pub recovered_at: Option<f64>,
    /// The summary's `final.travel_speed_last_5s`, m/s.
    pub travel_speed: f64,
    /// Messages lost, all talks together.
    pub messages_lost: u64,
    /// The summary's consensus settling time, s; None if the consensus had not settled
    /// at the end.
    pub consensus_settled_at: Option<f64>,
    /// Path length, mean over robots, m.
    pub path_length: f64,
    /// Control effort ∫|w| dt, mean over robots, rad.
    pub control_effort: f64,
    /// Whether the communication graph never split.
    pub connected_throughout: bool,
    /// Largest number of components of the communication graph.
    pub max_components: u64,
    /// First talk time at which the graph had more than one component, s.
    pub first_disconnected_at: Option<f64>,
    /// Robot 1's θ̃, ṽ, X̃, Ỹ at the end.
    pub consensus: [f64; 4],
    /// The final state's digest (16 hex digits), equal to `simulate`'s.
    pub digest: String,
}

/// One run.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Grid point index, 0-based.
    pub point: u32,
    /// Replicate index at the point, 0-based.
    pub replicate: u64,
    /// The run's `sim.seed`.
    pub seed: u64,
    /// None when the run could not start.
    pub outcome: Option<Outcome>,
    /// The first failure that applies; `Failure::None` when converged.
    pub failure: Failure,
    /// Wall-clock time of the run, ms (the only column that differs between two
    /// computations of the same run).
    pub wall_ms: f64,
}

impl Row {
    /// The run key (point, replicate): the table's sort order.
    pub fn key(&self) -> (u32, u64) {
        (self.point, self.replicate)
    }
    /// Whether the run converged (no failure).
    pub fn converged(&self) -> bool {
        self.failure == Failure::None
    }
}
