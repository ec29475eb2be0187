//! Two f64 lanes for evaluating two contacts at once ([`F2`]) and lane masks
//! ([`M2`]); a cache prefetch hint ([`prefetch_l2`]) and non-temporal stores of
//! the next state ([`stream_state`]).
//!
//! Why: the contact law's dependency chain (three square roots and two divisions)
//! is longer than the out-of-order window of one contact, so scalar evaluations
//! run one after the other at that chain's latency. Two contacts in the two lanes
//! of one SSE2 register share the chain: half the instructions per contact and
//! twice the work in flight.
//!
//! Every operation is the IEEE-754 operation of the scalar code, lane by lane
//! (add, sub, mul, div, sqrt are correctly rounded in both; `abs`, `neg` and
//! `copysign` act on the sign bit only; compares are ordered, false on NaN, like
//! `<` and `>`), so a lane holds the same bits as the scalar code would. There is
//! no FMA contraction. On x86_64 the lanes are SSE2 registers (part of the x86_64
//! baseline, so every x86_64 CPU has them); elsewhere plain pairs.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// Two f64 lanes.
#[derive(Clone, Copy, Debug)]
pub struct F2(
    #[cfg(target_arch = "x86_64")] __m128d,
    #[cfg(not(target_arch = "x86_64"))] [f64; 2],
);

/// Two lane masks (all bits set for true).
#[derive(Clone, Copy, Debug)]
pub struct M2(
    #[cfg(target_arch = "x86_64")] __m128d,
    #[cfg(not(target_arch = "x86_64"))] [bool; 2],
);

// SAFETY (every `unsafe` block in this file): the intrinsics used are SSE2, part
// of the x86_64 baseline, so the CPU has them whenever this code is compiled.

#[cfg(target_arch = "x86_64")]
impl F2 {
    /// Lanes (a, b).
    #[inline(always)]
    pub fn new(a: f64, b: f64) -> Self {
        unsafe { F2(_mm_set_pd(b, a)) }
    }
    /// The same value in both lanes.
    #[inline(always)]
    pub fn splat(x: f64) -> Self {
        unsafe { F2(_mm_set1_pd(x)) }
    }
    /// The lanes as (a, b).
    #[inline(always)]
    pub fn lanes(self) -> [f64; 2] {
        unsafe {
            [
                _mm_cvtsd_f64(self.0),
                _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)),
            ]
        }
    }
    /// Square root of each lane.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        unsafe { F2(_mm_sqrt_pd(self.0)) }
    }
    /// |x| of each lane (clears the sign bit, as `f64::abs`).
    #[inline(always)]
    pub fn abs(self) -> Self {
        unsafe { F2(_mm_andnot_pd(_mm_set1_pd(-0.0), self.0)) }
    }
    /// Magnitude of `self` with the sign of `sign`, lane by lane (as `f64::copysign`).
    #[inline(always)]
    pub fn copysign(self, sign: F2) -> Self {
        unsafe {
            let s = _mm_set1_pd(-0.0);
            F2(_mm_or_pd(_mm_andnot_pd(s, self.0), _mm_and_pd(s, sign.0)))
        }
    }
    /// Lanes where `self > other`.
    #[inline(always)]
    pub fn gt(self, other: F2) -> M2 {
        unsafe { M2(_mm_cmpgt_pd(self.0, other.0)) }
    }
    /// Lanes where `self < other`.
    #[inline(always)]
    pub fn lt(self, other: F2) -> M2 {
        unsafe { M2(_mm_cmplt_pd(self.0, other.0)) }
    }
}

#[cfg(target_arch = "x86_64")]
impl M2 {
    /// The same truth value in both lanes.
    #[inline(always)]
    pub fn splat(b: bool) -> Self {
        unsafe { M2(_mm_castsi128_pd(_mm_set1_epi64x(-(b as i64)))) }
    }
    /// `if mask { a } else { b }` lane by lane, without a branch.
    #[inline(always)]
    pub fn select(self, a: F2, b: F2) -> F2 {
        unsafe {
            F2(_mm_or_pd(
                _mm_and_pd(self.0, a.0),
                _mm_andnot_pd(self.0, b.0),
            ))
        }
    }
    /// Both lanes true.
    #[inline(always)]
    pub fn and(self, other: M2) -> M2 {
        unsafe { M2(_mm_and_pd(self.0, other.0)) }
    }
    /// The lanes as booleans.
    #[inline(always)]
    pub fn lanes(self) -> [bool; 2] {
        let bits = unsafe { _mm_movemask_pd(self.0) };
        [bits & 1 != 0, bits & 2 != 0]
    }
}

#[cfg(target_arch = "x86_64")]
macro_rules! lane_op {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl std::ops::$tr for F2 {
            type Output = F2;
            #[inline(always)]
            fn $f(self, o: F2) -> F2 {
                unsafe { F2($intr(self.0, o.0)) }
            }
        }
    };
}
#[cfg(target_arch = "x86_64")]
lane_op!(Add, add, _mm_add_pd);
#[cfg(target_arch = "x86_64")]
lane_op!(Sub, sub, _mm_sub_pd);
#[cfg(target_arch = "x86_64")]
lane_op!(Mul, mul, _mm_mul_pd);
#[cfg(target_arch = "x86_64")]
lane_op!(Div, div, _mm_div_pd);

#[cfg(target_arch = "x86_64")]
impl std::ops::Neg for F2 {
    type Output = F2;
    /// Flips the sign bit, as scalar negation.
    #[inline(always)]
    fn neg(self) -> F2 {
        unsafe { F2(_mm_xor_pd(_mm_set1_pd(-0.0), self.0)) }
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl F2 {
    #[inline(always)]
    pub fn new(a: f64, b: f64) -> Self {
        F2([a, b])
    }
    #[inline(always)]
    pub fn splat(x: f64) -> Self {
        F2([x, x])
    }
    #[inline(always)]
    pub fn lanes(self) -> [f64; 2] {
        self.0
    }
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        F2(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    pub fn abs(self) -> Self {
        F2(self.0.map(f64::abs))
    }
    #[inline(always)]
    pub fn copysign(self, sign: F2) -> Self {
        F2([self.0[0].copysign(sign.0[0]), self.0[1].copysign(sign.0[1])])
    }
    #[inline(always)]
    pub fn gt(self, o: F2) -> M2 {
        M2([self.0[0] > o.0[0], self.0[1] > o.0[1]])
    }
    #[inline(always)]
    pub fn lt(self, o: F2) -> M2 {
        M2([self.0[0] < o.0[0], self.0[1] < o.0[1]])
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl M2 {
    #[inline(always)]
    pub fn splat(b: bool) -> Self {
        M2([b, b])
    }
    #[inline(always)]
    pub fn select(self, a: F2, b: F2) -> F2 {
        F2([
            if self.0[0] { a.0[0] } else { b.0[0] },
            if self.0[1] { a.0[1] } else { b.0[1] },
        ])
    }
    #[inline(always)]
    pub fn and(self, o: M2) -> M2 {
        M2([self.0[0] & o.0[0], self.0[1] & o.0[1]])
    }
    #[inline(always)]
    pub fn lanes(self) -> [bool; 2] {
        self.0
    }
}

#[cfg(not(target_arch = "x86_64"))]
macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl std::ops::$tr for F2 {
            type Output = F2;
            #[inline(always)]
            fn $f(self, o: F2) -> F2 {
                F2([self.0[0] $op o.0[0], self.0[1] $op o.0[1]])
            }
        }
    };
}
#[cfg(not(target_arch = "x86_64"))]
lane_op!(Add, add, +);
#[cfg(not(target_arch = "x86_64"))]
lane_op!(Sub, sub, -);
#[cfg(not(target_arch = "x86_64"))]
lane_op!(Mul, mul, *);
#[cfg(not(target_arch = "x86_64"))]
lane_op!(Div, div, /);

#[cfg(not(target_arch = "x86_64"))]
impl std::ops::Neg for F2 {
    type Output = F2;
    #[inline(always)]
    fn neg(self) -> F2 {
        F2([-self.0[0], -self.0[1]])
    }
}

/// Ask for the cache line holding `at` to be brought into the L2 cache (a hint:
/// no memory is read, so any address is fine).
#[inline(always)]
pub fn prefetch_l2<T>(at: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE (x86_64 baseline); a prefetch never faults.
    unsafe {
        _mm_prefetch::<_MM_HINT_T1>(at as *const i8)
    };
    #[cfg(not(target_arch = "x86_64"))]
    let _ = at;
}

/// Write `x`, `v` and `w` to `x_out[k]`, `v_out[k]` and `w_out[k]` with
/// non-temporal stores: they go to memory without reading the old lines into the
/// cache first (half the traffic of an ordinary store to a line not cached) and
/// without evicting data that will be read again soon. For a next-state buffer
/// that is not read before it would have left the cache anyway. Follow the
/// stores with [`stream_fence`] before another thread may read them. Elsewhere
/// than on x86_64, ordinary stores.
///
/// # Safety
/// `x_out` and `v_out` start at 16-byte aligned addresses (then every element
/// is: a `DVec2` is 16 bytes).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub unsafe fn stream_state(
    x_out: &mut [glam::DVec2],
    v_out: &mut [glam::DVec2],
    w_out: &mut [f64],
    k: usize,
    x: glam::DVec2,
    v: glam::DVec2,
    w: f64,
) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 (x86_64 baseline); the elements are in bounds (indexed),
    // 16-byte aligned (the caller's contract) and 8-byte aligned (`f64`).
    unsafe {
        _mm_stream_pd(&mut x_out[k].x, _mm_set_pd(x.y, x.x));
        _mm_stream_pd(&mut v_out[k].x, _mm_set_pd(v.y, v.x));
        _mm_stream_si64(&mut w_out[k] as *mut f64 as *mut i64, w.to_bits() as i64);
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        x_out[k] = x;
        v_out[k] = v;
        w_out[k] = w;
    }
}

/// Order every [`stream_state`] store before the stores that follow (non-temporal
/// stores are not ordered by the fences of ordinary synchronisation).
#[inline(always)]
pub fn stream_fence() {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE (x86_64 baseline).
    unsafe {
        _mm_sfence()
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lane results equal the scalar operations bit for bit, signed zeros, NaN
    /// and infinities included.
    #[test]
    fn lanes_match_scalar_bits() {
        let xs = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            1e-300,
            3.7e12,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            0.1,
            -7.0e-9,
        ];
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        for &a in &xs {
            for &b in &xs {
                let (va, vb) = (F2::new(a, b), F2::new(b, a));
                let pairs = [
                    ((va + vb).lanes(), [a + b, b + a]),
                    ((va - vb).lanes(), [a - b, b - a]),
                    ((va * vb).lanes(), [a * b, b * a]),
                    ((va / vb).lanes(), [a / b, b / a]),
                    (va.sqrt().lanes(), [a.sqrt(), b.sqrt()]),
                    (va.abs().lanes(), [a.abs(), b.abs()]),
                    ((-va).lanes(), [-a, -b]),
                    (va.copysign(vb).lanes(), [a.copysign(b), b.copysign(a)]),
                    (
                        va.gt(vb).select(va, vb).lanes(),
                        [if a > b { a } else { b }, if b > a { b } else { a }],
                    ),
                ];
                for (got, want) in pairs {
                    assert!(same(got[0], want[0]) && same(got[1], want[1]), "{a} {b}");
                }
                assert_eq!(va.gt(vb).lanes(), [a > b, b > a]);
                assert_eq!(va.lt(vb).lanes(), [a < b, b < a]);
                let m = va.gt(vb).and(M2::splat(true));
                assert_eq!(m.lanes(), [a > b, b > a]);
                assert_eq!(va.gt(vb).and(M2::splat(false)).lanes(), [false, false]);
            }
        }
        assert_eq!(F2::splat(2.0).lanes(), [2.0, 2.0]);
    }

    /// Streamed stores land where ordinary ones would, bit for bit.
    #[test]
    fn streamed_state_reads_back() {
        use glam::DVec2;
        let n = 37;
        let (mut x, mut v, mut w) = (vec![DVec2::ZERO; n], vec![DVec2::ZERO; n], vec![0.0; n]);
        // The x86_64 ABI has malloc return 16-byte aligned blocks (elsewhere
        // `stream_state` makes ordinary stores and needs no alignment).
        let aligned = |p: *const DVec2| (p as usize).is_multiple_of(16);
        assert!(!cfg!(target_arch = "x86_64") || (aligned(x.as_ptr()) && aligned(v.as_ptr())));
        for k in 0..n {
            let f = k as f64;
            // SAFETY: the vectors' buffers are 16-byte aligned where it matters (asserted above).
            unsafe {
                stream_state(
                    &mut x,
                    &mut v,
                    &mut w,
                    k,
                    DVec2::new(f, -f),
                    DVec2::new(0.1 * f, -0.0),
                    f64::NAN,
                )
            };
        }
        stream_fence();
        for k in 0..n {
            let f = k as f64;
            assert_eq!(x[k], DVec2::new(f, -f));
            assert_eq!((v[k].x, v[k].y.to_bits()), (0.1 * f, (-0.0f64).to_bits()));
            assert_eq!(w[k].to_bits(), f64::NAN.to_bits());
        }
    }
}
