//! Seeded, portable random streams (ChaCha8), one per purpose, so that adding draws in one part
//! of a run never shifts the draws of another.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The random generator used everywhere: ChaCha8, identical on every platform.
pub type Rng = ChaCha8Rng;

/// What a random stream is used for; each purpose gets its own ChaCha8 stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Exploratory noise `E_t(x)` (docs/design.md §4).
    Noise = 1,
    /// Goal selection and home returns.
    Goals = 2,
    /// Observation noise of a simulated body.
    Body = 3,
    /// Observation noise added when evaluating "as observed".
    Evaluation = 4,
    /// Generation of target sets (random points, reachability checks).
    Targets = 5,
    /// A simulated robot's differences from its model (docs/design.md §2).
    Robot = 6,
}

/// The generator for `(seed, repetition, purpose)`: the seed and repetition select the key, the
/// purpose selects the ChaCha stream.
pub fn stream(seed: u64, repetition: u64, purpose: Stream) -> Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&repetition.to_le_bytes());
    key[16..24].copy_from_slice(b"gbabble1");
    let mut rng = Rng::from_seed(key);
    rng.set_stream(purpose as u64);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng as _;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(3, 0, Stream::Noise), |r, _| Some(r.random()))
            .collect();
        let b: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(3, 0, Stream::Noise), |r, _| Some(r.random()))
            .collect();
        let c: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(3, 0, Stream::Goals), |r, _| Some(r.random()))
            .collect();
        let d: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(3, 1, Stream::Noise), |r, _| Some(r.random()))
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
    }
}
