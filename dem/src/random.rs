//! Random draws: one generator family (`rand_pcg`, used through `rand`'s traits)
//! and the two transforms the project builds on it.
//!
//! [`pcg32`] is PCG32 (O'Neill 2014: 64-bit linear congruential state, XSH-RR output to 32 bits)
//! seeded as the reference implementation's `pcg32_srandom_r(seed, 54)`, so a
//! seed gives the same stream on every machine and in every PCG32
//! implementation. The random packings of [`crate::packing::generate_ring`]
//! use `rand_pcg::Pcg64Mcg` through `rand::Rng` (the same family).
//!
//! [`Draws`] maps the generator's 32-bit words to numbers with code of this
//! crate rather than `rand`'s distributions, whose values `rand` does not
//! promise to keep across versions: the benchmark ring and the test packings
//! built from a seed stay the same when the dependency is upgraded.

pub use rand::RngCore;
pub use rand_pcg::Pcg32;

/// PCG stream of [`pcg32`]: 54, the reference implementation's demo default.
pub const PCG32_STREAM: u64 = 54;

/// The PCG32 generator of `seed` on stream [`PCG32_STREAM`].
pub fn pcg32(seed: u64) -> Pcg32 {
    Pcg32::new(seed, PCG32_STREAM)
}

/// Uniform and Gaussian numbers from any `rand` generator.
pub trait Draws: RngCore {
    /// Uniform in the open interval (0, 1): 53 random bits from two 32-bit
    /// words (the first gives the high 32 bits), offset by half a unit of the
    /// last place so that neither 0 nor 1 occurs.
    fn uniform(&mut self) -> f64 {
        let hi = (self.next_u32() as u64) << 21;
        let lo = (self.next_u32() as u64) >> 11;
        ((hi | lo) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Two independent standard normal deviates (Box–Muller on two
    /// [`Draws::uniform`] numbers; the open interval keeps ln(u₁) finite).
    fn normal_pair(&mut self) -> (f64, f64) {
        let u1 = self.uniform();
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let a = std::f64::consts::TAU * u2;
        (r * a.cos(), r * a.sin())
    }
}

impl<R: RngCore + ?Sized> Draws for R {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pcg32_matches_the_reference_stream() {
        // First outputs of the reference pcg32-global-demo
        // (pcg32_srandom_r(42, 54)), as published with the PCG C library.
        let mut g = pcg32(42);
        let want = [
            0xa15c02b7u32,
            0x7b47f409,
            0xba1d3330,
            0x83d2f293,
            0xbfa4784b,
            0xcbed606e,
        ];
        for w in want {
            assert_eq!(g.next_u32(), w);
        }
    }

    #[test]
    fn uniform_stays_inside_the_open_interval() {
        let mut g = pcg32(1);
        let (mut lo, mut hi) = (1.0f64, 0.0f64);
        for _ in 0..100_000 {
            let u = g.uniform();
            lo = lo.min(u);
            hi = hi.max(u);
        }
        assert!(lo > 0.0 && hi < 1.0, "{lo} {hi}");
        // 1e5 draws: the extremes lie within ~1e-4 of the ends (P(miss) ≈ e⁻¹⁰).
        assert!(lo < 1e-4 && hi > 1.0 - 1e-4, "{lo} {hi}");
    }
}
