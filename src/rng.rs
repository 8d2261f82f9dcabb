//! Portable, seeded random streams.
//!
//! Every random quantity in wvbi comes from a ChaCha20 stream keyed by `(seed, stream name)`:
//! the 32-byte ChaCha key is `sha256(seed as u64 little-endian || stream name as UTF-8)`. Wind,
//! road and every run therefore get independent streams, and the bytes drawn depend on nothing
//! but the seed and the name: not on thread count, shard or platform. Consumers document the
//! order in which they draw from their stream.

use rand_chacha::ChaCha20Rng;
use rand_chacha::rand_core::SeedableRng;
use sha2::{Digest, Sha256};

/// The ChaCha20 stream for `(seed, name)`.
pub fn stream(seed: u64, name: &str) -> ChaCha20Rng {
    let mut hasher = Sha256::new();
    hasher.update(seed.to_le_bytes());
    hasher.update(name.as_bytes());
    let key: [u8; 32] = hasher.finalize().into();
    ChaCha20Rng::from_seed(key)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::Rng;

    #[test]
    fn streams_are_keyed_by_seed_and_name() {
        let a: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(1, "wind"), |r, _| Some(r.next_u64()))
            .collect();
        let b: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(1, "wind"), |r, _| Some(r.next_u64()))
            .collect();
        let c: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(1, "road"), |r, _| Some(r.next_u64()))
            .collect();
        let d: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(2, "wind"), |r, _| Some(r.next_u64()))
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
    }
}
