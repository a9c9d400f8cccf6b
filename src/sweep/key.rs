//! Seeds, run keys and shards: stable 64-bit hashes, the same on every machine, for any
//! thread count and for every program version that keeps this file's constants.
//!
//! - The **canonical point text** is `key=value` for each grid key, keys in alphabetical
//!   order, joined by `;`, with each value as TOML writes it (`robots.comm_range=1.5`,
//!   `avoidance.law="angle"`); empty for a sweep without a grid.
//! - A run's **seed** is `mix(fnv1a("formation-sim seed v1" ‖ 0 ‖ master_seed as 8 bytes
//!   LE ‖ point text ‖ 0 ‖ replicate as 8 bytes LE)) >> 1`: below 2^63, so it can be
//!   written as `sim.seed`. Adding a grid value or replicates does not change the seeds
//!   of existing runs; replicate r + 1 is not seed + 1.
//! - A run's **key hash** is the same with "formation-sim run v1" and no master seed;
//!   `--shard K/N` keeps the runs whose key hash mod N = K − 1.
//!
//! `fnv1a` is 64-bit FNV-1a; `mix` is the SplitMix64 finaliser, so that nearby inputs
//! give unrelated seeds and the shards come out even.

/// 64-bit FNV-1a over the parts, in order.
pub(crate) fn fnv1a(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for &b in *part {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// The SplitMix64 finaliser.
pub(crate) fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of replicate `r` at the point with canonical text `point`.
pub(crate) fn run_seed(master_seed: u64, point: &str, r: u64) -> u64 {
    mix(fnv1a(&[
        b"formation-sim seed v1\0",
        &master_seed.to_le_bytes(),
        point.as_bytes(),
        b"\0",
        &r.to_le_bytes(),
    ])) >> 1
}

/// The hash that places a run in a shard.
pub(crate) fn run_key_hash(point: &str, r: u64) -> u64 {
    mix(fnv1a(&[
        b"formation-sim run v1\0",
        point.as_bytes(),
        b"\0",
        &r.to_le_bytes(),
    ]))
}

/// A grid value as the canonical text writes it.
pub(crate) fn value_text(v: &toml::Value) -> String {
    v.to_string()
}

/// `--shard K/N`: the K-th of N shards, 1-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// Which shard, 1 ≤ k ≤ n.
    pub k: u64,
    /// Number of shards.
    pub n: u64,
}

impl Shard {
    /// Parses `K/N` with 1 ≤ K ≤ N.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = || {
            format!(
                "--shard {s:?}: must be K/N with 1 ≤ K ≤ N, such as 3/10 (Slurm: --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)"
            )
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: u64 = k.trim().parse().map_err(|_| bad())?;
        let n: u64 = n.trim().parse().map_err(|_| bad())?;
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Whether the run with this key hash belongs to the shard.
    pub fn holds(&self, key_hash: u64) -> bool {
        key_hash % self.n == self.k - 1
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Shard, String> {
        Shard::parse(s)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // From the FNV reference (Fowler, Noll, Vo): "" and "a".
        assert_eq!(fnv1a(&[b""]), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(&[b"a"]), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(&[b"foo", b"bar"]), fnv1a(&[b"foobar"]));
    }

    #[test]
    fn seeds_are_below_2_63_and_not_consecutive() {
        let s: Vec<u64> = (0..1000).map(|r| run_seed(1, "a=1", r)).collect();
        assert!(s.iter().all(|&x| x < 1 << 63));
        assert!(s.windows(2).all(|w| w[1] != w[0] + 1 && w[1] != w[0]));
        assert_ne!(run_seed(1, "a=1", 0), run_seed(2, "a=1", 0));
        assert_ne!(run_seed(1, "a=1", 0), run_seed(1, "a=2", 0));
    }

    #[test]
    fn shards_are_disjoint_complete_and_even() {
        let n = 7;
        let shards: Vec<Shard> = (1..=n).map(|k| Shard { k, n }).collect();
        let mut counts = vec![0usize; n as usize];
        for r in 0..7000 {
            let h = run_key_hash("robots.comm_range=2.0", r);
            let owners: Vec<usize> = (0..n as usize).filter(|&i| shards[i].holds(h)).collect();
            assert_eq!(owners.len(), 1);
            counts[owners[0]] += 1;
        }
        assert!(
            counts.iter().all(|&c| (850..1150).contains(&c)),
            "{counts:?}"
        );
    }

    #[test]
    fn shard_text_is_checked() {
        assert_eq!(Shard::parse("3/10"), Ok(Shard { k: 3, n: 10 }));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", ""] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
