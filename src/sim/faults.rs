//! Faults (`[faults]`, docs/algorithm.md "Faults"): a robot that fails at a time (it
//! stops moving and talking; as a body it stays), messages lost at random, and noise in
//! the robots' motion and in the position each robot's law reads. Every draw is a pure
//! function of the run's seed and of what it is drawn for (talk and robots, or step,
//! robot and channel), so nothing depends on threads, and a probability or a standard
//! deviation of 0 draws nothing.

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
    /// Motion noise (`motion_noise`): each step adds to the position a Gaussian of
    /// standard deviation σ·√dt per axis, m (σ in m/√s).
    pub motion_noise: f64,
    /// Heading noise (`heading_noise`): each step adds to θ a Gaussian of standard
    /// deviation σ·√dt, rad (σ in rad/√s).
    pub heading_noise: f64,
    /// Position-measurement noise (`position_noise`): the position each robot's law
    /// reads is off by a fresh Gaussian of this standard deviation per axis at every
    /// step, m.
    pub position_noise: f64,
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

impl FaultSpec {
    /// Whether some messages go unheard: a robot fails, or messages are lost.
    pub(crate) fn drops_messages(&self) -> bool {
        self.fail.is_some() || self.message_loss > 0.0
    }

    /// Whether any noise is on.
    pub(crate) fn noisy(&self) -> bool {
        self.motion_noise > 0.0 || self.heading_noise > 0.0 || self.position_noise > 0.0
    }

    /// A standard normal draw for robot `i` at step `step` on channel `channel`
    /// (Box–Muller from two hashed uniforms).
    pub(crate) fn gauss(&self, step: u64, i: usize, channel: u64) -> f64 {
        let h = mix(mix(mix(self.seed ^ 0x6e6f_6973_6500_0000 ^ channel) ^ step) ^ i as u64);
        let u1 = ((h >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64);
        let u2 = (mix(h) >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(std::f64::consts::TAU * u2)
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

    #[test]
    fn noise_draws_are_standard_normal_and_repeatable() {
        let f = FaultSpec {
            seed: 3,
            ..FaultSpec::default()
        };
        let xs: Vec<f64> = (0..20_000).map(|s| f.gauss(s, 4, 1)).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        // 2·10^4 draws: the mean within 4 σ/√n = 0.028, the variance within 5 %.
        assert!(
            mean.abs() < 0.028 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
        assert_eq!(f.gauss(10, 4, 1), f.gauss(10, 4, 1));
        assert_ne!(f.gauss(10, 4, 1), f.gauss(10, 4, 2));
    }
}
