//! Seed derivation: one root seed per manifest, one derived seed per agent
//! and per purpose.
//!
//! This function is part of the contract: the env-server derives an agent's
//! seed from the manifest's root seed and the agent's id and sends it in the
//! Welcome, so an agent started by hand gets the same seed as one started by
//! the launcher. Changing it changes every recorded episode; the golden
//! values in the tests pin it.

/// FNV-1a over the label, mixed with the root by SplitMix64's finaliser.
/// Both are fixed, portable and independent of any crate's version.
pub fn derive_seed(root: u64, label: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in label.as_bytes() {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    splitmix64(root ^ h)
}

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Labels used for derived seeds, so no two purposes share a stream.
pub mod label {
    /// The world's own RNG (layouts, random starts).
    pub const WORLD: &str = "world";
    /// An agent's RNG: `agent/<agent id>`.
    pub fn agent(id: &crate::AgentId) -> String {
        format!("agent/{id}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Cross-checked with an independent Python implementation.
    const GOLDEN_WORLD_7: u64 = 958987420019347132;
    const GOLDEN_HELPER_7: u64 = 18059463067405233670;

    #[test]
    fn golden_values_pin_the_derivation() {
        // Fixed forever: every recording's seeds depend on them.
        assert_eq!(derive_seed(0, ""), 14087677454934409008);
        assert_eq!(derive_seed(7, "world"), GOLDEN_WORLD_7);
        assert_eq!(derive_seed(7, "agent/helper"), GOLDEN_HELPER_7);
    }

    #[test]
    fn labels_and_roots_separate_streams() {
        assert_ne!(derive_seed(1, "agent/a"), derive_seed(1, "agent/b"));
        assert_ne!(derive_seed(1, "agent/a"), derive_seed(2, "agent/a"));
        assert_eq!(derive_seed(42, "world"), derive_seed(42, "world"));
    }
}
