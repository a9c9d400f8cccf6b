//! Faults (`[faults]`, docs/algorithm.md "Faults"): a robot that fails at a time (it
//! stops moving and talking; as a body it stays), and messages lost at random. Every
//! draw is a pure function of the run's seed, the talk and the two robots, so losses do
//! not depend on threads, and a loss probability of 0 draws nothing.

/// `[faults]`, validated.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FaultSpec {
    /// The robot (0-based) that fails, and the step at which it does.
    pub fail: Option<(usize, u64)>,
    /// The probability that one message (robot j's values reaching robot i at one
    /// talk) is lost.
    pub message_loss: f64,
    /// The seed of the losses (the scenario's `sim.seed`).
    pub seed: u64,
}

impl FaultSpec {
    /// Whether the message from robot `j` to robot `i` at talk `talk` is lost.
    pub(crate) fn lost(&self, talk: u64, i: u32, j: u32) -> bool {
        if self.message_loss <= 0.0 {
            return false;
        }
        let h = mix(mix(mix(self.seed ^ 0x6d65_7373_6167_6573) ^ talk)
            ^ (u64::from(i) << 32 | u64::from(j)));
        // The top 53 bits as a uniform draw in [0, 1).
        ((h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)) < self.message_loss
    }
}

/// SplitMix64's finaliser: a bijective mix of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn losses_are_repeatable_and_near_their_probability() {
        let f = FaultSpec {
            message_loss: 0.3,
            seed: 7,
            ..FaultSpec::default()
        };
        let mut lost = 0;
        for talk in 0..100 {
            for i in 0..10 {
                for j in 0..10 {
                    lost += usize::from(f.lost(talk, i, j));
                    assert_eq!(f.lost(talk, i, j), f.lost(talk, i, j));
                }
            }
        }
        // 10^4 draws at p = 0.3: 3000 ± 46 (1 σ).
        assert!((2800..3200).contains(&lost), "{lost}");
        let none = FaultSpec::default();
        assert!(!(0..1000).any(|t| none.lost(t, 1, 2)));
        // The direction matters: i hearing j is not j hearing i.
        assert!((0..200).any(|t| f.lost(t, 1, 2) != f.lost(t, 2, 1)));
    }
}
