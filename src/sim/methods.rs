//! Formation methods other than Savkin's law (docs/algorithm.md, "Other formation
//! methods"), under the same limits (V_m ≤ v ≤ V_M, |w| ≤ w_max), the same r_c graph
//! and talk period, and the same avoidance switch (which reads each law's target):
//!
//! - leader–follower, separation–bearing (l–ψ) control in the Cartesian form of its
//!   feedback linearisation (Desai, Ostrowski and Kumar 2001; Das et al. 2002);
//! - displacement-based consensus (Ren and Beard 2008; Oh, Park and Ahn 2015).
//!
//! Both steer an off-axle point P = z + d·u of the robot (d ahead of the axle), whose
//! velocity the unicycle can set freely: for a wanted Ṗ, v = u·Ṗ and w = (u⊥·Ṗ)/d;
//! then v is clamped to [V_m, V_M] and w to [−w_max, w_max].

use glam::DVec2;

/// Which formation law the robots run (`formation.method`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Savkin's consensus law with the fictitious target (the default).
    Savkin,
    /// Leader–follower: robot `leader` (0-based) drives along the frame of travel at
    /// `speed`; every other robot keeps its Table 2 offset to its own leader in a chain
    /// towards it ([`chain_leader`]).
    LeaderFollower {
        /// The leader, 0-based.
        leader: usize,
        /// The leader's speed, m/s.
        speed: f64,
    },
    /// Displacement-based consensus: u_i = k Σ_j a_ij ((z_j − z_i) − (C_j − C_i)) plus
    /// the common drift ṽ_i along the frame of travel.
    Displacement,
}

impl Method {
    /// The name scenario files use.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Savkin => "savkin",
            Method::LeaderFollower { .. } => "leader_follower",
            Method::Displacement => "displacement",
        }
    }
}

/// The gains every off-axle method shares (`formation.gain`, `formation.offset`).
#[derive(Clone, Copy, Debug)]
pub struct PointControl {
    /// k, 1/s: the error feedback gain.
    pub gain: f64,
    /// d, m: how far ahead of the axle the controlled point lies.
    pub offset: f64,
    /// V_m, V_M, m/s.
    pub v_min: f64,
    /// V_M, m/s.
    pub v_max: f64,
    /// w_max, rad/s.
    pub w_max: f64,
}

impl PointControl {
    /// The unicycle inputs that give the off-axle point of a robot heading `u` the
    /// velocity `pdot`, clamped to the limits: v = u·Ṗ, w = (u⊥·Ṗ)/d.
    pub fn inputs(&self, u: DVec2, pdot: DVec2) -> (f64, f64) {
        let v = u.dot(pdot).clamp(self.v_min, self.v_max);
        let w = (u.perp().dot(pdot) / self.offset).clamp(-self.w_max, self.w_max);
        (v, w)
    }
}

/// The robot whose pose robot `i` keeps its offset to, in a chain towards `leader`:
/// i + 1 for robots below the leader's index, i − 1 above it (so with Table 2's delta
/// and robot 3 leading, 2 and 4 follow 3, 1 follows 2, 5 follows 4: a tree of two
/// chains). None for the leader.
pub fn chain_leader(i: usize, leader: usize) -> Option<usize> {
    match i.cmp(&leader) {
        std::cmp::Ordering::Less => Some(i + 1),
        std::cmp::Ordering::Greater => Some(i - 1),
        std::cmp::Ordering::Equal => None,
    }
}

/// What a follower senses of its leader: pose, heading and speed now.
#[derive(Clone, Copy, Debug)]
pub struct LeaderState {
    /// Position, m.
    pub z: DVec2,
    /// Unit heading.
    pub u: DVec2,
    /// Forward speed, m/s.
    pub v: f64,
    /// Turn rate, rad/s.
    pub w: f64,
}

/// Leader–follower (l–ψ) for a follower at `z` heading `u` whose offset to its leader
/// is `rel` = C_i − C_leader in the leader's body frame (x along its heading): the
/// follower's axle should be at z_L + R(θ_L)·rel, so its off-axle point at P_d = z_L +
/// R(θ_L)·(rel + (d, 0)); that point moves at Ṗ_d = v_L u_L + w_L (R(θ_L)·(rel + (d,
/// 0)))⊥ (the leader's motion, sensed), and Ṗ = Ṗ_d + k (P_d − P). Returns (v, w, P_d).
pub fn follow(
    c: &PointControl,
    z: DVec2,
    u: DVec2,
    rel: DVec2,
    leader: &LeaderState,
) -> (f64, f64, DVec2) {
    let r = leader.u.rotate(rel + DVec2::new(c.offset, 0.0));
    let desired = leader.z + r;
    let desired_vel = leader.u * leader.v + r.perp() * leader.w;
    let p = z + u * c.offset;
    let pdot = desired_vel + (desired - p) * c.gain;
    let (v, w) = c.inputs(u, pdot);
    (v, w, desired)
}

/// Displacement-based consensus for a robot at `z` heading `u` with slot offset `ci`
/// (world frame, R C_i), given each neighbour's position and world offset R C_j, and
/// the drift `drift` (ṽ_i along the frame of travel): Ṗ = drift + k Σ_j ((z_j − z_i) −
/// (C_j − C_i)). Returns (v, w, the point P + Ṗ·1 s it heads for).
pub fn displace(
    c: &PointControl,
    z: DVec2,
    u: DVec2,
    ci: DVec2,
    neighbours: impl Iterator<Item = (DVec2, DVec2)>,
    drift: DVec2,
) -> (f64, f64, DVec2) {
    let mut sum = DVec2::ZERO;
    for (zj, cj) in neighbours {
        sum += (zj - z) - (cj - ci);
    }
    let pdot = drift + sum * c.gain;
    let p = z + u * c.offset;
    let (v, w) = c.inputs(u, pdot);
    (v, w, p + pdot)
}

#[cfg(test)]
mod tests {
    use super::*;

    const C: PointControl = PointControl {
        gain: 1.0,
        offset: 0.25,
        v_min: 0.2,
        v_max: 1.5,
        w_max: 2.0,
    };

    #[test]
    fn the_off_axle_point_sets_speed_and_turn() {
        // Heading +x, wanted point velocity (1, 0.25): v = 1, w = 0.25 / 0.25 = 1.
        assert_eq!(C.inputs(DVec2::X, DVec2::new(1.0, 0.25)), (1.0, 1.0));
        // Clamped: backwards gives V_m; a large sideways wish gives w_max.
        assert_eq!(C.inputs(DVec2::X, DVec2::new(-3.0, 5.0)), (0.2, 2.0));
    }

    #[test]
    fn a_follower_tracks_its_offset_behind_the_leader_by_hand() {
        // Leader at (2, 0) heading +y at 1 m/s, not turning; the follower's offset is
        // 1 m behind (rel = (−1, 0) in the leader's frame): its axle belongs at (2, −1),
        // its off-axle point at P_d = (2, −0.75). The follower at (2, −1.5) heading +y:
        // P = (2, −1.25), error (0, 0.5), Ṗ = (0, 1) + (0, 0.5) = (0, 1.5): v = 1.5, w = 0.
        let leader = LeaderState {
            z: DVec2::new(2.0, 0.0),
            u: DVec2::Y,
            v: 1.0,
            w: 0.0,
        };
        let (v, w, pd) = follow(
            &C,
            DVec2::new(2.0, -1.5),
            DVec2::Y,
            DVec2::new(-1.0, 0.0),
            &leader,
        );
        assert!((pd - DVec2::new(2.0, -0.75)).length() < 1e-15);
        assert!((v - 1.5).abs() < 1e-15 && w.abs() < 1e-15, "{v} {w}");
        // Offset to the side: a turning leader moves the wanted point sideways too.
        let turning = LeaderState { w: 0.5, ..leader };
        let (_, w2, _) = follow(
            &C,
            DVec2::new(2.0, -1.5),
            DVec2::Y,
            DVec2::new(-1.0, 0.0),
            &turning,
        );
        // Ṗ_d gains w_L·(R·(rel + (d, 0)))⊥ = 0.5·(0, −0.75)⊥ = (0.375, 0): w = (u⊥·Ṗ)/d
        // = −0.375 / 0.25 = −1.5.
        assert!((w2 + 1.5).abs() < 1e-12, "{w2}");
        assert_eq!(chain_leader(0, 2), Some(1));
        assert_eq!(chain_leader(4, 2), Some(3));
        assert_eq!(chain_leader(2, 2), None);
    }

    #[test]
    fn displacement_sums_the_offset_errors_by_hand() {
        // Robot at the origin heading +x, slot C_i = (0, 0); neighbours at (1, 0.5) with
        // C_j = (1, 0) (0.5 m too high) and (−1, 0) with C_j = (−1, 0) (exact). Drift
        // (0.8, 0): Ṗ = (0.8, 0) + (0, 0.5) = (0.8, 0.5): v = 0.8, w = 0.5 / 0.25 = 2.
        let nbs = [
            (DVec2::new(1.0, 0.5), DVec2::new(1.0, 0.0)),
            (DVec2::new(-1.0, 0.0), DVec2::new(-1.0, 0.0)),
        ];
        let (v, w, aim) = displace(
            &C,
            DVec2::ZERO,
            DVec2::X,
            DVec2::ZERO,
            nbs.into_iter(),
            DVec2::new(0.8, 0.0),
        );
        assert!(
            (v - 0.8).abs() < 1e-15 && (w - 2.0).abs() < 1e-15,
            "{v} {w}"
        );
        assert!((aim - DVec2::new(1.05, 0.5)).length() < 1e-15);
    }
}
