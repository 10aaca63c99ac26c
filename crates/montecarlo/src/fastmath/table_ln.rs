//! The kernel's f32 logarithm by a 16-cell table: x = 2^k·z, z ∈ [√2/2, √2), z in one of 16
//! cells by its top four mantissa bits; ln z = ln c_i + log1p(r) with r = z·(1/c_i) − 1,
//! |r| < 0.04, and log1p(r) by its Taylor polynomial to r⁵. The dependency chain is the
//! reduction, one lane-wise table lookup (`vpermps` on AVX-512, two `vpermps` + a blend on
//! AVX2, an index on the scalar fallback: the same values, so the same bits on every
//! instruction set) and five fused multiply–adds (the kernel is latency-bound).
//!
//! **Error bound** (u = 2⁻²⁴). The identity ln z = log1p(z·invc − 1) − ln invc is exact for
//! any stored invc, so the table's values only enter through their rounding:
//! - the stored −ln invc and −log₂ invc are f64 values rounded once to f32, |·| < ½: ≤ u/4
//!   (test `log_tables_are_what_their_definition_says` recomputes all 48 entries in f64);
//! - r = fl(z·invc − 1) (one FMA, the product exact inside it): |r̂ − r| ≤ u·|r| ≤ 0.04u; the
//!   cells give |r| < 0.0393 (cell 9, where invc = 1 so that x near 1 has no cancellation);
//! - log1p(r) ≈ r + r²·p(r), p = −½ + r/3 − r²/4 + r³/5: truncation ≤ |r|⁶/(6(1 − |r|))
//!   < 0.012u; the three FMAs of p err by ≤ 0.53u, which reaches y through r² ≤ 0.0016 as
//!   ≤ 0.001u; r²'s rounding ≤ 0.0004u; y's own rounding ≤ 0.04u: |ŷ − ln(z·invc)| ≤ 0.1u;
//! - natural log: fl(fl(k·C₂ + ln c) + ŷ) + k·C₁ with k·C₁ exact (C₁ = 0.693359375, 9 bits,
//!   |k| < 2¹⁵), C₂'s rounding × |k| ≤ 150: ≤ 0.016u; the two inner roundings ≤ u/4 each;
//!   the last ≤ u·|ln x|: **|ln̂ x − ln x| ≤ 0.87u + u·|ln x|**;
//! - base-2 part for q: l = fl(ŷ·log₂e + log₂ c) (one FMA), |l| ≤ ½: table u/4, ŷ's error ×
//!   1.4427 ≤ 0.144u, log₂e's rounding × |y| ≤ 0.04u, the FMA's rounding u/4:
//!   **|l̂ − l| ≤ 0.69u**.
//!
//! Tested by `table_ln_is_within_its_bound` (2.7·10⁵ arguments: random normal floats of every
//! exponent, near 1, every cell boundary ± 3 ulp and scaled, products of two kernel uniforms).
//! No `unsafe`: lane arrays become registers by `bytemuck::cast` (`lanes`).

#![allow(clippy::inline_always)]

use super::philox::LANES;

/// The bits of √2/2 (rounded up): z = x·2^−k has its bits in [LN_OFF, LN_OFF + 2²³), i.e.
/// z ∈ [√2/2, √2) (musl's `logf` offset), so |log₂ z| ≤ ½.
pub(super) const LN_OFF: u32 = 0x3f35_04f3;

/// 1/c_i rounded to f32, c_i the midpoint of cell i (cell i: the bits of z in
/// [LN_OFF + i·2¹⁹, LN_OFF + (i + 1)·2¹⁹)); exactly 1 for cell 9, which holds z = 1, so that
/// ln x is computed without cancellation near x = 1. Any value near 1/c_i would do: the
/// identity ln z = log1p(z·invc − 1) − ln invc is exact, only |r| depends on the choice.
pub(super) const LN_INVC: [u32; 16] = [
    0x3fb1_1b17,
    0x3fa9_c3f0,
    0x3fa3_025b,
    0x3f9c_c52b,
    0x3f96_fdbc,
    0x3f91_9f80,
    0x3f8c_9f9f,
    0x3f87_f4b6,
    0x3f83_9693,
    0x3f80_0000,
    0x3f6f_2613,
    0x3f61_f4c2,
    0x3f56_2494,
    0x3f4b_80e6,
    0x3f41_df0e,
    0x3f39_1c17,
];
/// −ln(invc_i) (computed in f64, rounded once to f32: error ≤ 2⁻²⁶ as |·| < ½).
pub(super) const LN_LOGC: [u32; 16] = [
    0xbea6_4153,
    0xbe90_950b,
    0xbe77_943a,
    0xbe4f_9de1,
    0xbe29_27d2,
    0xbe04_1641,
    0xbdc0_a06c,
    0xbd76_fd78,
    0xbce2_7bd5,
    0x0000_0000,
    0x3d8b_73b6,
    0x3dff_aa6d,
    0x3e36_d19c,
    0x3e6b_0087,
    0x3e8e_53c5,
    0x3ea6_014d,
];
/// −log₂(invc_i) (computed in f64, rounded once to f32: error ≤ 2⁻²⁶ as |·| < ½).
pub(super) const LN_LOG2C: [u32; 16] = [
    0xbeef_db03,
    0xbed0_9689,
    0xbeb2_972c,
    0xbe95_c388,
    0xbe74_0a35,
    0xbe3e_8fa9,
    0xbe0a_f365,
    0xbdb2_2a6c,
    0xbd23_5f9b,
    0x0000_0000,
    0x3dc9_2fcc,
    0x3e38_6c80,
    0x3e83_e03a,
    0x3ea9_84a5,
    0x3ecd_55b5,
    0x3eef_7ea6,
];

/// The three tables as f32 values (bits above: exact, checked by a test against their
/// definition).
#[derive(Clone, Copy, Debug)]
pub(super) struct LnTables {
    pub(super) invc: [f32; LANES],
    pub(super) logc: [f32; LANES],
    pub(super) log2c: [f32; LANES],
}

pub(super) const LN_TABLES: LnTables = LnTables {
    invc: bits_to_f32(LN_INVC),
    logc: bits_to_f32(LN_LOGC),
    log2c: bits_to_f32(LN_LOG2C),
};

pub(super) const fn bits_to_f32(b: [u32; 16]) -> [f32; 16] {
    let mut out = [0.0; 16];
    let mut i = 0;
    while i < 16 {
        out[i] = f32::from_bits(b[i]);
        i += 1;
    }
    out
}

/// A lane-wise lookup `t[idx[i]]` of a 16-entry table (`idx[i]` < 16), one implementation per
/// instruction set; all return the same values (a lookup is exact), so the kernel's bits do not
/// depend on which one runs.
pub(crate) trait Table16: Copy {
    /// `out[i] = t[idx[i]]` for the 16 lanes.
    fn lookup(self, t: &[f32; LANES], idx: &[u32; LANES]) -> [f32; LANES];
}

/// The scalar fallback: an index per lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ScalarTable;

impl Table16 for ScalarTable {
    #[inline(always)]
    fn lookup(self, t: &[f32; LANES], idx: &[u32; LANES]) -> [f32; LANES] {
        let mut out = [0.0; LANES];
        for (o, &i) in out.iter_mut().zip(idx) {
            *o = t[(i & 15) as usize];
        }
        out
    }
}

/// AVX-512: one `vpermps` (the table in one zmm register).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub(super) struct V4Table(pulp::x86::V4);

/// AVX2: two `vpermps` (the table's halves) and a `vblendvps` on bit 3 of the index, per 8 lanes.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub(super) struct V3Table(pulp::x86::V3);

/// Reinterpretations between lane arrays and vector registers: `bytemuck::cast` (both sides
/// `Pod` and of the same size, checked at compile time; `__m512*` with bytemuck's `avx512_simd`
/// feature), so the crate needs no `unsafe`.
#[cfg(target_arch = "x86_64")]
mod lanes {
    use bytemuck::cast;
    use core::arch::x86_64::{__m256, __m256i, __m512, __m512i};
    #[inline(always)]
    pub(super) fn f32x16(x: [f32; 16]) -> __m512 {
        cast(x)
    }
    #[inline(always)]
    pub(super) fn u32x16(x: [u32; 16]) -> __m512i {
        cast(x)
    }
    #[inline(always)]
    pub(super) fn from_f32x16(x: __m512) -> [f32; 16] {
        cast(x)
    }
    #[inline(always)]
    pub(super) fn f32x8x2(x: [f32; 16]) -> [__m256; 2] {
        cast(x)
    }
    #[inline(always)]
    pub(super) fn u32x8x2(x: [u32; 16]) -> [__m256i; 2] {
        cast(x)
    }
    #[inline(always)]
    pub(super) fn from_f32x8x2(x: [__m256; 2]) -> [f32; 16] {
        cast(x)
    }
}

#[cfg(target_arch = "x86_64")]
impl Table16 for V4Table {
    #[inline(always)]
    fn lookup(self, t: &[f32; LANES], idx: &[u32; LANES]) -> [f32; LANES] {
        let r = self
            .0
            .avx512f
            ._mm512_permutexvar_ps(lanes::u32x16(*idx), lanes::f32x16(*t));
        lanes::from_f32x16(r)
    }
}

#[cfg(target_arch = "x86_64")]
impl Table16 for V3Table {
    #[inline(always)]
    fn lookup(self, t: &[f32; LANES], idx: &[u32; LANES]) -> [f32; LANES] {
        let s = self.0;
        let [lo, hi] = lanes::f32x8x2(*t);
        let out = lanes::u32x8x2(*idx).map(|i| {
            let a = s.avx2._mm256_permutevar8x32_ps(lo, i);
            let b = s.avx2._mm256_permutevar8x32_ps(hi, i);
            // Bit 3 of the index into the sign bit, which `vblendvps` reads.
            let m = s.avx._mm256_castsi256_ps(s.avx2._mm256_slli_epi32::<28>(i));
            s.avx._mm256_blendv_ps(a, b, m)
        });
        lanes::from_f32x8x2(out)
    }
}

/// The kernel body generic over the lookup, run inside pulp's dispatch with the table of the
/// instruction set that `pulp::Arch` found.
pub(super) trait TableOp {
    type Output;
    fn run<T: Table16>(self, t: T) -> Self::Output;
}

pub(super) struct WithTable<K, T>(K, T);

impl<K: TableOp, T: Table16> pulp::WithSimd for WithTable<K, T> {
    type Output = K::Output;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> K::Output {
        self.0.run(self.1)
    }
}

/// Runs `k` on the widest instruction set of `arch`, with that set's table lookup.
#[inline(always)]
pub(super) fn dispatch_with_table<K: TableOp>(arch: pulp::Arch, k: K) -> K::Output {
    match arch {
        #[cfg(target_arch = "x86_64")]
        pulp::Arch::V4(s) => pulp::Simd::vectorize(s, WithTable(k, V4Table(s))),
        #[cfg(target_arch = "x86_64")]
        pulp::Arch::V3(s) => pulp::Simd::vectorize(s, WithTable(k, V3Table(s))),
        // The scalar set (and any set pulp may add: same bits, only slower).
        _ => pulp::Arch::Scalar.dispatch(WithTable(k, ScalarTable)),
    }
}

/// The reduction x = 2^k·z (x a positive normal f32): (k as f32, z, the cell of z).
#[inline(always)]
pub(super) fn ln_reduce(x: f32) -> (f32, f32, u32) {
    let ix = x.to_bits().wrapping_sub(LN_OFF);
    // Arithmetic shift: k < 0 for x < √2/2.
    let k = (ix as i32) >> 23;
    let z = f32::from_bits(x.to_bits().wrapping_sub((k as u32) << 23));
    (k as f32, z, (ix >> 19) & 15)
}

/// log1p(r) for |r| < 0.04 by its Taylor polynomial r − r²/2 + r³/3 − r⁴/4 + r⁵/5 (truncation
/// error ≤ |r|⁶/(6(1 − |r|)) < 7.2e−10 ≈ 0.012·2⁻²⁴).
#[inline(always)]
pub(super) fn log1p_small(r: f32) -> f32 {
    let p = 0.2f32
        .mul_add(r, -0.25)
        .mul_add(r, 1.0 / 3.0)
        .mul_add(r, -0.5);
    (r * r).mul_add(p, r)
}

/// k·ln 2 split as k·C₁ (exact for |k| < 2¹⁵: C₁ has 9 significant bits) + k·C₂ (Cephes).
pub(super) const LN2_C1: f32 = 0.693_359_4;
pub(super) const LN2_C2: f32 = -2.121_944_4e-4;

/// ln x of 16 lanes (positive normal f32), by the table (error ≤ 0.87·2⁻²⁴ + 2⁻²⁴·|ln x|).
#[inline(always)]
pub(super) fn ln_lanes<T: Table16>(tab: T, x: &[f32; LANES]) -> [f32; LANES] {
    let (mut kf, mut z, mut idx) = ([0.0f32; LANES], [0.0f32; LANES], [0u32; LANES]);
    for i in 0..LANES {
        (kf[i], z[i], idx[i]) = ln_reduce(x[i]);
    }
    let invc = tab.lookup(&LN_TABLES.invc, &idx);
    let logc = tab.lookup(&LN_TABLES.logc, &idx);
    let mut out = [0.0f32; LANES];
    for i in 0..LANES {
        let y = log1p_small(z[i].mul_add(invc[i], -1.0));
        out[i] = (kf[i].mul_add(LN2_C2, logc[i]) + y) + kf[i] * LN2_C1;
    }
    out
}

/// (k, log₂ z) of 16 lanes, x = 2^k·z, |log₂ z| ≤ ½ (error of log₂ z ≤ 0.69·2⁻²⁴).
#[inline(always)]
pub(super) fn log2_parts_lanes<T: Table16>(
    tab: T,
    x: &[f32; LANES],
) -> ([f32; LANES], [f32; LANES]) {
    let (mut kf, mut z, mut idx) = ([0.0f32; LANES], [0.0f32; LANES], [0u32; LANES]);
    for i in 0..LANES {
        (kf[i], z[i], idx[i]) = ln_reduce(x[i]);
    }
    let invc = tab.lookup(&LN_TABLES.invc, &idx);
    let log2c = tab.lookup(&LN_TABLES.log2c, &idx);
    let mut l = [0.0f32; LANES];
    for i in 0..LANES {
        let y = log1p_small(z[i].mul_add(invc[i], -1.0));
        l[i] = y.mul_add(std::f32::consts::LOG2_E, log2c[i]);
    }
    (kf, l)
}

/// 2^x for x ∈ [−½, ½] (Cephes `exp2f`'s polynomial: relative error ≤ 1.7e−7).
#[inline(always)]
pub(super) fn exp2_reduced_f32(x: f32) -> f32 {
    let mut p = 1.535_336_2e-4_f32;
    for c in [
        1.339_887_4e-3,
        9.618_437e-3,
        5.550_332_5e-2,
        2.402_264_8e-1,
        6.931_472e-1,
    ] {
        p = p.mul_add(x, c);
    }
    p.mul_add(x, 1.0)
}
