//! A stable 64-bit hash for identities written to files: a checkpoint's case,
//! a sweep member's resolved case, a sweep's fingerprint, a shared packing's
//! key. FNV-1a, because it is the same on every machine and Rust version
//! (std's hasher is randomly keyed and may change between releases) and needs
//! no crate; it is not a cryptographic hash, which nothing here needs.

/// FNV-1a (64 bit) of `bytes`.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_published_test_vectors() {
        // FNV-1a 64 reference values (Fowler–Noll–Vo test suite).
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
