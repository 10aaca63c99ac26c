//! Branch-free `ln` and `exp` over slices, so that the compiler can vectorise the drop's
//! transcendental work (it dominated the profile: ≈ 60 % of the time in libm calls).
//!
//! Method: the fdlibm algorithms (`e_log.c`, `e_exp.c`; error < 1 ulp), with the table-free
//! argument reductions written as bit operations and selects instead of branches, and the
//! integer ↔ float conversions done with the 2⁵² magic-number trick (no `i64 → f64` instruction
//! is needed, which SSE2/AVX2 lack). No fused multiply–add is used here, so every code path (scalar,
//! SSE2, AVX2) gives bit-identical results (the f32 interferer kernel below uses explicit,
//! correctly rounded `mul_add` instead). Tested against `std` to ≤ 2 ulp.
//!
//! Domains: [`ln_in_place`] takes positive normal finite numbers (the callers pass d² > 0 and
//! products of uniforms in (0, 1], both ≥ 2⁻⁴²⁴); [`exp_in_place`] is exact to < 1 ulp on
//! [−708, ln f64::MAX] and returns 0 below −708 (where the true value is subnormal,
//! < 3.3e−308) and +∞ above.

//!
//! Submodules: [`philox`] (the counter-based generator of the interferer kernel), [`table_ln`]
//! (its f32 logarithm by a 16-cell table) and [`kernel`] (the proposed fast path's interferer
//! kernel, with its error bound).

// `inline(always)` is what compiles the kernel's helpers inside pulp's target-feature function
// (a helper left out of line runs without AVX, at a fraction of the speed).
#![allow(clippy::inline_always)]

pub(crate) mod kernel;
pub(crate) mod philox;
pub(crate) mod table_ln;

pub(crate) use kernel::{
    AnnulusBuffers, AnnulusLaw, HalfAlphaSplit, annulus_fill, interference_sum,
};
pub use kernel::{Isa, floor_interference_sum};
pub(crate) use philox::{LANES, PhiloxKey};

#[cfg(test)]
mod tests;

const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-01;
const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
/// 2⁵² as f64: `from_bits(2⁵²'s exponent | small integer) − 2⁵²` converts without `cvtsi2sd`.
const TWO52: f64 = 4_503_599_627_370_496.0;
/// 1.5·2⁵²: adding it rounds to the nearest integer (for |x| < 2⁵¹) and leaves that integer in
/// the low mantissa bits.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

#[inline(always)]
fn ln1(x: f64) -> f64 {
    const LG1: f64 = 6.666_666_666_666_735_130e-01;
    const LG2: f64 = 3.999_999_999_940_941_908e-01;
    const LG3: f64 = 2.857_142_874_366_239_149e-01;
    const LG4: f64 = 2.222_219_843_214_978_396e-01;
    const LG5: f64 = 1.818_357_216_161_805_012e-01;
    const LG6: f64 = 1.531_383_769_920_937_332e-01;
    const LG7: f64 = 1.479_819_860_511_658_591e-01;
    let bits = x.to_bits();
    // Reduce to 1 + f ∈ [√2/2, √2): shift the high word so that the exponent rolls over at
    // √2 (fdlibm/musl's trick), read k off it, and re-bias the mantissa.
    let hx = (bits >> 32) + (0x3ff0_0000 - 0x3fe6_a09e);
    let k_biased = hx >> 20; // k + 1023, in [1, 2046] for normal input
    let dk = f64::from_bits(TWO52.to_bits() | k_biased) - (TWO52 + 1023.0);
    let hm = (hx & 0x000f_ffff) + 0x3fe6_a09e;
    let m = f64::from_bits((hm << 32) | (bits & 0xffff_ffff));
    let f = m - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI
}

#[inline(always)]
fn exp1(x: f64) -> f64 {
    const P1: f64 = 1.666_666_666_666_660_190_37e-01;
    const P2: f64 = -2.777_777_777_701_559_338_42e-03;
    const P3: f64 = 6.613_756_321_437_934_361_17e-05;
    const P4: f64 = -1.653_390_220_546_525_153_90e-06;
    const P5: f64 = 4.138_136_797_057_238_460_39e-08;
    const X_MAX: f64 = 709.782_712_893_384; // ln(f64::MAX)
    let xc = x.clamp(-708.0, X_MAX);
    let t = xc * std::f64::consts::LOG2_E + ROUND_MAGIC;
    let kf = t - ROUND_MAGIC;
    // k ∈ [−1021, 1024]: the low bits of t hold it in two's complement.
    let k = t.to_bits().wrapping_sub(ROUND_MAGIC.to_bits());
    let hi = xc - kf * LN2_HI;
    let lo = kf * LN2_LO;
    let r = hi - lo;
    let rr = r * r;
    let c = r - rr * (P1 + rr * (P2 + rr * (P3 + rr * (P4 + rr * P5))));
    let y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    // 2^k as 2·2^(k−1) so that k = 1024 (x near ln f64::MAX) stays representable; 2y is exact
    // and (2y)·2^(k−1) is an exact power-of-two scaling (the result is normal on the domain).
    let v = (2.0 * y) * f64::from_bits(k.wrapping_add(1022) << 52);
    if x < -708.0 {
        0.0
    } else if x > X_MAX {
        f64::INFINITY
    } else {
        v
    }
}

/// Natural logarithm of every element, in place (see the module docs for the domain).
///
/// Runs under pulp's best instruction set for this CPU (AVX2 where present): the loop is
/// auto-vectorised four lanes wide. Without FMA contraction the result is the same bit for
/// bit on every instruction set.
pub(crate) fn ln_in_place(arch: pulp::Arch, xs: &mut [f64]) {
    arch.dispatch(
        #[inline(always)]
        || {
            for x in xs {
                *x = ln1(*x);
            }
        },
    );
}

/// `x ↦ exp(c·x)` for every element, in place (dispatched as [`ln_in_place`]).
pub(crate) fn exp_scaled_in_place(arch: pulp::Arch, xs: &mut [f64], c: f64) {
    arch.dispatch(
        #[inline(always)]
        || {
            for x in xs {
                *x = exp1(c * *x);
            }
        },
    );
}
