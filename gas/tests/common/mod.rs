//! Helpers shared by the gas integration tests (`mod common;`).

/// Deterministic pseudo-random number in [0, 1): the k-th of one seeded PCG32
/// stream (jumped ahead to it: two 32-bit words a number), so a value depends
/// on its index alone.
pub fn hash01(k: usize) -> f64 {
    use rand::Rng;
    let mut g = rand_pcg::Pcg32::new(0x5EED, 54);
    g.advance(2 * k as u64);
    g.gen::<f64>()
}
