//! Every limit a scenario's values are held to, in one leaf module (README, "Limits"):
//! they keep any input the program accepts within what a run can allocate, draw and
//! represent, so that nothing a user types makes it panic or hang.

/// Most robots a scenario may have (checked before anything is allocated).
pub const MAX_ROBOTS: usize = 10_000_000;
/// Most pixels on a side of a rendered frame.
pub const MAX_SIDE: i64 = 16384;
/// Most integration steps in one run.
pub const MAX_STEPS: f64 = 1e9;
/// Longest scenario (or sweep) name: it becomes a folder name (most file systems allow
/// 255 bytes).
pub const MAX_NAME_BYTES: usize = 200;
/// Vertices a polygon or wall may have (its simplicity check is quadratic in them).
pub const MAX_VERTICES: usize = 4096;
/// Largest magnitude any number of a scenario may have (m, s, m/s, rad/s, …). Far
/// beyond any robot, and small enough that no product or sum the simulation forms from
/// such numbers can overflow to infinity.
pub const MAX_MAGNITUDE: f64 = 1e9;
/// Largest scenario file read, bytes (explicit poses for 10^5 robots take about 4 MB).
pub const MAX_FILE_BYTES: u64 = 32 << 20;

/// Why `name` cannot name an output folder, if it cannot: the rule for a scenario's and
/// a sweep's `name`.
pub fn folder_name_problem(name: &str) -> Option<String> {
    if name.trim().is_empty() {
        Some("must not be empty".into())
    } else if name.contains(['/', '\\']) || name == "." || name == ".." {
        Some(format!("must not contain path separators (got {name:?})"))
    } else if name.chars().any(char::is_control) {
        // It names the output folder: a file name every file system takes.
        Some(format!(
            "must not contain control characters such as NUL (got {name:?})"
        ))
    } else if name.len() > MAX_NAME_BYTES {
        Some(format!(
            "must be at most {MAX_NAME_BYTES} bytes, as it names the output folder (got {})",
            name.len()
        ))
    } else {
        None
    }
}
