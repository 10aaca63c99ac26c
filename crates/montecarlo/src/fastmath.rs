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

// `inline(always)` is what compiles the kernel's helpers inside pulp's target-feature function
// (a helper left out of line runs without AVX, at a fraction of the speed: docs/performance.md).
#![allow(clippy::inline_always)]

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

// ---------------------------------------------------------------------------------------------
// The interferer kernel of the proposed scheme's fast path (Issue 15): counter-based words
// (Philox4x32-7), the per-interferer arithmetic in f32 over 16 logical lanes, f64 sums.
// The polynomials and products are written with `mul_add` (Issue 15, session 6): one rounding
// instead of two and half the length of each Horner chain (the loop is latency-bound); the
// scalar fallback then calls libm's correctly rounded `fmaf` (slow, but bit-identical).
// ---------------------------------------------------------------------------------------------

/// Philox4x32 multipliers and Weyl key increments (Salmon et al., "Parallel random numbers: as
/// easy as 1, 2, 3", SC 2011; the constants of Random123).
const PHILOX_M0: u64 = 0xD251_1F53;
const PHILOX_M1: u64 = 0xCD9E_8D57;
const PHILOX_W0: u32 = 0x9E37_79B9;
const PHILOX_W1: u32 = 0xBB67_AE85;
/// Rounds of Philox4x32 the kernel uses: 7, the fewest that Salmon et al. (SC 2011, Table 2)
/// found Crush-resistant (SmallCrush, Crush and BigCrush passed for every counter and key
/// pattern they tested, including counters incremented in one word, as ours are); Random123's
/// default 10 adds three rounds of margin against unknown weaknesses, which costs ≈ 12 % of the
/// kernel here (docs/performance.md, "session 6", where the argument is spelled out).
const PHILOX_ROUNDS: usize = 7;
/// Round keys kept: enough for Random123's 10-round variant too (the known-answer tests check
/// both, through the same code).
const PHILOX_MAX_ROUNDS: usize = 10;

/// Logical lanes of the kernel: 16 interferers per step and 16 f64 partial sums, whatever the
/// instruction set (AVX-512 runs them as one zmm of f32, AVX2 as two ymm, scalar one by one),
/// so the sums — and the bits — do not depend on the vector width.
pub(crate) const LANES: usize = 16;

/// The round keys of a Philox4x32 key (k₀, k₁): round r uses (k₀ + r·W₀, k₁ + r·W₁).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PhiloxKey {
    rounds: [[u32; 2]; PHILOX_MAX_ROUNDS],
}

impl PhiloxKey {
    /// The key (seed mod 2³², seed div 2³²): one key per run; the streams of its chunks differ
    /// by counter (see `runner.rs`).
    pub(crate) fn from_seed(seed: u64) -> Self {
        let (mut k0, mut k1) = (seed as u32, (seed >> 32) as u32);
        let mut rounds = [[0; 2]; PHILOX_MAX_ROUNDS];
        for r in &mut rounds {
            *r = [k0, k1];
            k0 = k0.wrapping_add(PHILOX_W0);
            k1 = k1.wrapping_add(PHILOX_W1);
        }
        Self { rounds }
    }

    /// The four output words of counter `ctr` (Philox4x32-7, the kernel's generator).
    #[inline(always)]
    pub(crate) fn block(&self, ctr: [u32; 4]) -> [u32; 4] {
        self.block_rounds::<PHILOX_ROUNDS>(ctr)
    }

    /// The four output words of counter `ctr` after `R` ≤ 10 rounds (Philox4x32-R, bit-exact
    /// with Random123's `philox4x32_R`).
    ///
    /// Written on u64 lanes whose high halves are don't-care (every multiply masks its input
    /// to 32 bits, the output is truncated): a vectorised multiply is then one `vpmuludq` per
    /// 32 × 32 → 64 product, with no packing between the rounds.
    #[inline(always)]
    fn block_rounds<const R: usize>(&self, ctr: [u32; 4]) -> [u32; 4] {
        const LO: u64 = 0xffff_ffff;
        const { assert!(R <= PHILOX_MAX_ROUNDS) };
        let [mut x0, mut x1, mut x2, mut x3] = ctr.map(u64::from);
        for &[k0, k1] in &self.rounds[..R] {
            let p0 = (x0 & LO) * PHILOX_M0;
            let p1 = (x2 & LO) * PHILOX_M1;
            x0 = (p1 >> 32) ^ x1 ^ u64::from(k0);
            x1 = p1;
            x2 = (p0 >> 32) ^ x3 ^ u64::from(k1);
            x3 = p0;
        }
        [x0 as u32, x1 as u32, x2 as u32, x3 as u32]
    }
}

/// A uniform on (0, 1] from 32 random bits: the midpoint (j + ½)·2⁻³² rounded once to f32
/// (relative error ≤ 2⁻²⁴; the two integer → float conversions are of 16-bit values, exact
/// with the signed conversion every instruction set has). Never 0, so its log is finite.
#[inline(always)]
fn unit_f32(x: u32) -> f32 {
    const INV: f32 = 1.0 / 65_536.0;
    let hi = ((x >> 16) as i32) as f32;
    let lo = ((x & 0xffff) as i32) as f32;
    (hi + (lo + 0.5) * INV) * INV
}

/// 1.5·2²³: adding it rounds an f32 of magnitude < 2²² to the nearest integer.
const ROUND32: f32 = 12_582_912.0;

// ---------------------------------------------------------------------------------------------
// The table logarithm (Issue 15, session 7): x = 2^k·z, z ∈ [√2/2, √2), z in one of 16 cells
// by its top four mantissa bits; ln z = ln c_i + log1p(r) with r = z·(1/c_i) − 1, |r| < 0.04,
// and log1p(r) by its Taylor polynomial to r⁵. The dependency chain is the reduction, one
// lane-wise table lookup (`vpermps` on AVX-512, two `vpermps` + a blend on AVX2, an index on
// the scalar fallback: the same values) and five fused multiply–adds, where Cephes `logf`'s
// degree-8 Horner polynomial needed eleven dependent operations (the kernel is latency-bound).
// Error bound: docs/performance.md, "Session 7"; tests `table_ln_is_within_its_bound` and
// `log_tables_are_what_their_definition_says`.
// ---------------------------------------------------------------------------------------------

/// The bits of √2/2 (rounded up): z = x·2^−k has its bits in [LN_OFF, LN_OFF + 2²³), i.e.
/// z ∈ [√2/2, √2) (musl's `logf` offset), so |log₂ z| ≤ ½.
const LN_OFF: u32 = 0x3f35_04f3;

/// 1/c_i rounded to f32, c_i the midpoint of cell i (cell i: the bits of z in
/// [LN_OFF + i·2¹⁹, LN_OFF + (i + 1)·2¹⁹)); exactly 1 for cell 9, which holds z = 1, so that
/// ln x is computed without cancellation near x = 1. Any value near 1/c_i would do: the
/// identity ln z = log1p(z·invc − 1) − ln invc is exact, only |r| depends on the choice.
const LN_INVC: [u32; 16] = [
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
const LN_LOGC: [u32; 16] = [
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
const LN_LOG2C: [u32; 16] = [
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
struct LnTables {
    invc: [f32; LANES],
    logc: [f32; LANES],
    log2c: [f32; LANES],
}

const LN_TABLES: LnTables = LnTables {
    invc: bits_to_f32(LN_INVC),
    logc: bits_to_f32(LN_LOGC),
    log2c: bits_to_f32(LN_LOG2C),
};

const fn bits_to_f32(b: [u32; 16]) -> [f32; 16] {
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
struct V4Table(pulp::x86::V4);

/// AVX2: two `vpermps` (the table's halves) and a `vblendvps` on bit 3 of the index, per 8 lanes.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
struct V3Table(pulp::x86::V3);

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
trait TableOp {
    type Output;
    fn run<T: Table16>(self, t: T) -> Self::Output;
}

struct WithTable<K, T>(K, T);

impl<K: TableOp, T: Table16> pulp::WithSimd for WithTable<K, T> {
    type Output = K::Output;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> K::Output {
        self.0.run(self.1)
    }
}

/// Runs `k` on the widest instruction set of `arch`, with that set's table lookup.
#[inline(always)]
fn dispatch_with_table<K: TableOp>(arch: pulp::Arch, k: K) -> K::Output {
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
fn ln_reduce(x: f32) -> (f32, f32, u32) {
    let ix = x.to_bits().wrapping_sub(LN_OFF);
    // Arithmetic shift: k < 0 for x < √2/2.
    let k = (ix as i32) >> 23;
    let z = f32::from_bits(x.to_bits().wrapping_sub((k as u32) << 23));
    (k as f32, z, (ix >> 19) & 15)
}

/// log1p(r) for |r| < 0.04 by its Taylor polynomial r − r²/2 + r³/3 − r⁴/4 + r⁵/5 (truncation
/// error ≤ |r|⁶/(6(1 − |r|)) < 7.2e−10 ≈ 0.012·2⁻²⁴).
#[inline(always)]
fn log1p_small(r: f32) -> f32 {
    let p = 0.2f32
        .mul_add(r, -0.25)
        .mul_add(r, 1.0 / 3.0)
        .mul_add(r, -0.5);
    (r * r).mul_add(p, r)
}

/// k·ln 2 split as k·C₁ (exact for |k| < 2¹⁵: C₁ has 9 significant bits) + k·C₂ (Cephes).
const LN2_C1: f32 = 0.693_359_4;
const LN2_C2: f32 = -2.121_944_4e-4;

/// ln x of 16 lanes (positive normal f32), by the table (error ≤ 0.87·2⁻²⁴ + 2⁻²⁴·|ln x|).
#[inline(always)]
fn ln_lanes<T: Table16>(tab: T, x: &[f32; LANES]) -> [f32; LANES] {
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
fn log2_parts_lanes<T: Table16>(tab: T, x: &[f32; LANES]) -> ([f32; LANES], [f32; LANES]) {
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
fn exp2_reduced_f32(x: f32) -> f32 {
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

/// Where the interferers of one drop lie and how their terms are scaled: everything the kernel
/// needs besides the words, in f32, in units of the nearest possible interferer.
///
/// With d₀² = u_k/(λπ) + h_min² (m², the smallest d² an interferer beyond u_k can have), the
/// kernel computes q = d²/d₀² = A + B·U₁ + h²·C (≥ 1), h = h_min + h_span·U₂, and the term
/// q^{−α/2}·G with G = −ln(U₃U₄) (m = 2) or −ln U₃ (m = 1), a Gamma(m, 1) sample. The caller
/// multiplies the sum by d₀^{−α}·Ω/m (in f64). Working relative to d₀ keeps every term in
/// (0, G] — no f32 overflow or underflow for any valid network — and the exponent of
/// q^{−α/2} = 2^{−(α/2)·log₂ q} is split exactly (α/2 = a_hi + a_lo, a_hi with 12 bits, so that
/// a_hi·k is exact and its integer part leaves the rounding error of the rest at ≈ 2⁻²⁴).
#[derive(Clone, Copy, Debug)]
pub(crate) struct AnnulusLaw {
    a: f32,
    b: f32,
    c: f32,
    h_min: f32,
    h_span: f32,
    half_alpha: f32,
    half_alpha_hi: f32,
    half_alpha_lo: f32,
    /// Gamma(2) (two uniforms) or Gamma(1) (one).
    m2: bool,
}

/// The exponent α/2 of an [`AnnulusLaw`] split as α/2 = a_hi + a_lo (f32 each, a_hi with 12
/// significant bits so that a_hi·k is exact for |k| < 2¹²): it depends on α only, so a run
/// computes it once ([`HalfAlphaSplit::new`]) instead of once per drop (its `log2`, `floor`,
/// `exp2` and `round` were ≈ 1 % of a drop). Same values as computed per drop before.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct HalfAlphaSplit {
    half_alpha: f32,
    hi: f32,
    lo: f32,
}

impl HalfAlphaSplit {
    /// The split of α/2 for the path-loss exponent `alpha` (> 0, finite; dimensionless).
    pub(crate) fn new(alpha: f64) -> Self {
        let half_alpha = alpha / 2.0;
        // 12 significant bits: a_hi·k is exact in f32 for |k| < 2¹².
        let e = half_alpha.log2().floor();
        let quantum = (e - 11.0).exp2();
        let hi = (half_alpha / quantum).round() * quantum;
        Self {
            half_alpha: half_alpha as f32,
            hi: hi as f32,
            lo: (half_alpha - hi) as f32,
        }
    }
}

impl AnnulusLaw {
    /// The law of the interferers on u ∈ (u_k, u_k + rest] (u = λπr², dimensionless) with
    /// heights U(h_min, h_min + h_span) (m), path-loss exponent α, Gamma(m, 1) gains for
    /// m ∈ {1, 2}; returns it with d₀² (m²). `u_k > 0`, `lambda_pi > 0` (m⁻²).
    pub(crate) fn new(
        u_k: f64,
        rest: f64,
        lambda_pi: f64,
        h_min: f64,
        h_span: f64,
        alpha: f64,
        m2: bool,
    ) -> (Self, f64) {
        Self::with_split(
            u_k,
            rest,
            lambda_pi,
            h_min,
            h_span,
            HalfAlphaSplit::new(alpha),
            m2,
        )
    }

    /// [`Self::new`] with α/2 already split (computed once per run by [`HalfAlphaSplit::new`]).
    #[inline]
    pub(crate) fn with_split(
        u_k: f64,
        rest: f64,
        lambda_pi: f64,
        h_min: f64,
        h_span: f64,
        split: HalfAlphaSplit,
        m2: bool,
    ) -> (Self, f64) {
        let d0sq = u_k / lambda_pi + h_min * h_min;
        (
            Self {
                a: (u_k / lambda_pi / d0sq) as f32,
                b: (rest / lambda_pi / d0sq) as f32,
                c: (1.0 / d0sq) as f32,
                h_min: h_min as f32,
                h_span: h_span as f32,
                half_alpha: split.half_alpha,
                half_alpha_hi: split.hi,
                half_alpha_lo: split.lo,
                m2,
            },
            d0sq,
        )
    }

    /// The terms q^{−α/2}·G of 16 interferers from their words (`w[k][i]`: word k of lane i; see
    /// the type's docs).
    #[cfg(test)]
    #[inline(always)]
    fn terms<T: Table16>(&self, tab: T, w: &[[u32; LANES]; 4]) -> [f32; LANES] {
        let (q, u) = self.prepare(w);
        self.finish(tab, &q, &u)
    }

    /// The first stage of [`Self::terms`]: q and the product of the gain's uniforms (no
    /// logarithm yet).
    #[inline(always)]
    fn prepare(&self, w: &[[u32; LANES]; 4]) -> ([f32; LANES], [f32; LANES]) {
        let q = self.qs(&w[0], &w[1]);
        let mut u = [0.0f32; LANES];
        for i in 0..LANES {
            u[i] = if self.m2 {
                unit_f32(w[2][i]) * unit_f32(w[3][i])
            } else {
                unit_f32(w[2][i])
            };
        }
        (q, u)
    }

    /// The second stage of [`Self::terms`]: q^{−α/2}·(−ln Π U).
    #[inline(always)]
    fn finish<T: Table16>(&self, tab: T, q: &[f32; LANES], u: &[f32; LANES]) -> [f32; LANES] {
        let path = self.paths_of_q(tab, q);
        let ln_u = ln_lanes(tab, u);
        let mut t = [0.0f32; LANES];
        for i in 0..LANES {
            t[i] = path[i] * -ln_u[i];
        }
        t
    }

    /// One interferer's term from its four words, by the scalar lookup (for the tests: the
    /// same operations as [`Self::terms`], hence the same bits).
    #[cfg(test)]
    fn term(&self, w: [u32; 4]) -> f32 {
        self.terms(ScalarTable, &w.map(|x| [x; LANES]))[0]
    }

    /// q = d²/d₀² of 16 interferers whose position and height words are `w0`, `w1`.
    #[inline(always)]
    fn qs(&self, w0: &[u32; LANES], w1: &[u32; LANES]) -> [f32; LANES] {
        let mut q = [0.0f32; LANES];
        for i in 0..LANES {
            let h = self.h_span.mul_add(unit_f32(w1[i]), self.h_min);
            q[i] = (h * h).mul_add(self.c, self.b.mul_add(unit_f32(w0[i]), self.a));
        }
        q
    }

    /// (q, q^{−α/2}) of 16 interferers whose position and height words are `w0`, `w1`.
    #[inline(always)]
    fn paths<T: Table16>(
        &self,
        tab: T,
        w0: &[u32; LANES],
        w1: &[u32; LANES],
    ) -> ([f32; LANES], [f32; LANES]) {
        let q = self.qs(w0, w1);
        (q, self.paths_of_q(tab, &q))
    }

    /// q^{−α/2} of 16 interferers.
    #[inline(always)]
    fn paths_of_q<T: Table16>(&self, tab: T, q: &[f32; LANES]) -> [f32; LANES] {
        let (kf, l) = log2_parts_lanes(tab, q);
        let mut path = [0.0f32; LANES];
        for i in 0..LANES {
            // l = log₂ of the reduced mantissa, |l| ≤ ½.
            let t1 = self.half_alpha_hi * kf[i]; // exact
            let n1 = (t1 + ROUND32) - ROUND32;
            let s = (t1 - n1) + self.half_alpha_lo.mul_add(kf[i], self.half_alpha * l[i]);
            let n2 = (s + ROUND32) - ROUND32;
            let r = s - n2; // exact, in [−½, ½]
            // q^{−α/2} = 2^{−(n1 + n2)} · 2^{−r}; the power of two by its bits, 0 when it would
            // be subnormal (the term is then < 2⁻¹²⁵ of the nearest possible interferer's).
            let e = (-(n1 + n2) + ROUND32).to_bits() as i32 - ROUND32.to_bits() as i32;
            let pow2 = f32::from_bits(((e + 127).max(0) as u32) << 23);
            let pow2 = if e >= -125 { pow2 } else { 0.0 };
            path[i] = exp2_reduced_f32(-r) * pow2;
        }
        path
    }
}

/// The 16 Philox blocks of counters (base + i, stream), transposed: `w[k][i]` is word k of lane i.
#[inline(always)]
fn blocks(key: &PhiloxKey, base: u32, stream: [u32; 3]) -> [[u32; LANES]; 4] {
    let mut w = [[0u32; LANES]; 4];
    for i in 0..LANES {
        let b = key.block([base + i as u32, stream[0], stream[1], stream[2]]);
        for k in 0..4 {
            w[k][i] = b[k];
        }
    }
    w
}

/// Σ_j q_j^{−α/2}·G_j over the interferers j = 0 … n − 1 of one drop, interferer j drawing the
/// Philox block of counter (j, stream[0], stream[1], stream[2]). Terms in f32, sums in 16 f64
/// lanes (lane i takes j ≡ i mod 16, in order) added up in a fixed tree at the end: the same
/// bits on every instruction set: the f32 kernel uses explicit fused multiply–adds
/// (`mul_add`: one correctly rounded IEEE operation, `vfmadd` on AVX2/AVX-512, libm `fmaf` on the
/// scalar fallback — the same bits everywhere), exact table lookups, and otherwise plain
/// operations, which Rust never contracts.
struct InterferenceKernel<'a> {
    law: &'a AnnulusLaw,
    key: &'a PhiloxKey,
    stream: [u32; 3],
    n: u32,
}

impl TableOp for InterferenceKernel<'_> {
    type Output = f64;
    #[inline(always)]
    fn run<T: Table16>(self, tab: T) -> f64 {
        let Self {
            law,
            key,
            stream,
            n,
        } = self;
        let mut acc = [0.0f64; LANES];
        let full = n / LANES as u32;
        // Blocks of BLOCK steps in two stages — the words, q and Π U of every step first, then
        // the logarithms and powers — so that the independent dependency chains of a block's
        // steps follow each other in program order (the loop is latency-bound). Each lane
        // still adds its terms in the order of j: the same bits as one step at a time.
        const BLOCK: usize = 4;
        let n_blocks = full / BLOCK as u32;
        for bb in 0..n_blocks {
            let mut q = [[0.0f32; LANES]; BLOCK];
            let mut u = [[0.0f32; LANES]; BLOCK];
            for s in 0..BLOCK {
                let base = (bb * BLOCK as u32 + s as u32) * LANES as u32;
                (q[s], u[s]) = law.prepare(&blocks(key, base, stream));
            }
            for s in 0..BLOCK {
                let t = law.finish(tab, &q[s], &u[s]);
                for (a, t) in acc.iter_mut().zip(t) {
                    *a += f64::from(t);
                }
            }
        }
        // The tail: the 0–3 full steps left and the last, partial one (≤ BLOCK steps in all),
        // as one more two-stage block of that many steps (one step at a time, the tail ran
        // its chains back to back: ≈ 2.5 of a drop's ≈ 28 steps). Terms beyond n are masked
        // to +0, which leaves a lane's sum unchanged (the sums are ≥ +0): the same bits.
        let first = n_blocks * BLOCK as u32;
        let steps = (n.div_ceil(LANES as u32) - first) as usize;
        if steps > 0 {
            let mut q = [[0.0f32; LANES]; BLOCK];
            let mut u = [[0.0f32; LANES]; BLOCK];
            for s in 0..steps {
                let base = (first + s as u32) * LANES as u32;
                (q[s], u[s]) = law.prepare(&blocks(key, base, stream));
            }
            for s in 0..steps {
                let base = (first + s as u32) * LANES as u32;
                let t = law.finish(tab, &q[s], &u[s]);
                for (i, (a, t)) in acc.iter_mut().zip(t).enumerate() {
                    *a += if base + (i as u32) < n {
                        f64::from(t)
                    } else {
                        0.0
                    };
                }
            }
        }
        // A fixed pairwise tree over the 16 lanes.
        let mut w = LANES;
        while w > 1 {
            w /= 2;
            for i in 0..w {
                acc[i] += acc[i + w];
            }
        }
        acc[0]
    }
}

/// Σ q^{−α/2}·G over `n` interferers drawn from `key` at counters (j, `stream`) — see
/// [`AnnulusLaw`] for the units; dispatched to the widest instruction set of `arch`.
pub(crate) fn interference_sum(
    arch: pulp::Arch,
    law: &AnnulusLaw,
    key: &PhiloxKey,
    stream: [u32; 3],
    n: u32,
) -> f64 {
    dispatch_with_table(
        arch,
        InterferenceKernel {
            law,
            key,
            stream,
            n,
        },
    )
}
/// Per-UAV outputs of [`annulus_fill`], in the units of [`AnnulusLaw`] (relative to the
/// nearest possible UAV of the annulus, d₀): entry j is UAV j of the annulus. The buffers are
/// `n` rounded up to [`LANES`] long; entries from `n` on are padding (+0 terms and powers,
/// q = +∞) and are never read by the selections.
#[derive(Debug, Default)]
pub(crate) struct AnnulusBuffers {
    /// Interference term q^{−α/2}·G (G ~ Gamma(m, 1), the interference gain).
    pub(crate) term: Vec<f32>,
    /// Received power q^{−α/2}·A (A ~ Gamma(m, 1), the serving power gain ‖h‖² in units Ω/m).
    pub(crate) power: Vec<f32>,
    /// q = d²/d₀² (≥ 1).
    pub(crate) q: Vec<f32>,
}

/// First counter word of the m = 2 blocks that hold the A uniforms (above every UAV index: the
/// annulus holds fewer than 2³⁰ UAVs).
const EXTRA_COUNTER: u32 = 1 << 31;

/// The all-scheme kernel: for each UAV j of the annulus its q, its interference term and its
/// received power, from the Philox block of counter (j, `stream`) (words: position, height,
/// G's uniform(s), and for m = 1 A's uniform); for m = 2 A's two uniforms are half of the block
/// of counter (2³¹ + ⌊j/2⌋, `stream`) (1.5 blocks per UAV instead of 2). Returns Σ_j terms, summed as in
/// [`interference_sum`] (16 f64 lanes, fixed tree: the same bits on every instruction set).
struct FillKernel<'a> {
    law: &'a AnnulusLaw,
    key: &'a PhiloxKey,
    stream: [u32; 3],
    n: u32,
    out: &'a mut AnnulusBuffers,
}

impl FillKernel<'_> {
    #[inline(always)]
    fn run_m<T: Table16, const M2: bool>(self, tab: T) -> f64 {
        let Self {
            law,
            key,
            stream,
            n,
            out,
        } = self;
        let mut acc = [0.0f64; LANES];
        let steps = n.div_ceil(LANES as u32) as usize;
        let (term, power, q) = (
            &mut out.term[..steps * LANES],
            &mut out.power[..steps * LANES],
            &mut out.q[..steps * LANES],
        );
        for (b, ((tt, pp), qq)) in term
            .chunks_exact_mut(LANES)
            .zip(power.chunks_exact_mut(LANES))
            .zip(q.chunks_exact_mut(LANES))
            .enumerate()
        {
            let base = (b * LANES) as u32;
            let w = blocks(key, base, stream);
            // m = 2: A's two uniforms for UAVs base + 2i′ and base + 2i′ + 1 are the four words
            // of the block of counter (2³¹ + base/2 + i′, stream) — half a block per UAV.
            let mut extra = [[0u32; LANES]; 2];
            if M2 {
                let mut v = [[0u32; 4]; LANES / 2];
                for (i, v) in v.iter_mut().enumerate() {
                    let c = EXTRA_COUNTER + base / 2 + i as u32;
                    *v = key.block([c, stream[0], stream[1], stream[2]]);
                }
                for i in 0..LANES {
                    let v = v[i / 2];
                    let (e0, e1) = if i % 2 == 0 {
                        (v[0], v[1])
                    } else {
                        (v[2], v[3])
                    };
                    extra[0][i] = e0;
                    extra[1][i] = e1;
                }
            }
            let (mut g, mut a) = ([0.0f32; LANES], [0.0f32; LANES]);
            for i in 0..LANES {
                (g[i], a[i]) = if M2 {
                    (
                        unit_f32(w[2][i]) * unit_f32(w[3][i]),
                        unit_f32(extra[0][i]) * unit_f32(extra[1][i]),
                    )
                } else {
                    (unit_f32(w[2][i]), unit_f32(w[3][i]))
                };
            }
            let (qj, path) = law.paths(tab, &w[0], &w[1]);
            let (ln_g, ln_a) = (ln_lanes(tab, &g), ln_lanes(tab, &a));
            let mut t = [0.0f32; LANES];
            let mut p = [0.0f32; LANES];
            let mut r = [0.0f32; LANES];
            for i in 0..LANES {
                let valid = base + (i as u32) < n;
                t[i] = if valid { path[i] * -ln_g[i] } else { 0.0 };
                p[i] = if valid { path[i] * -ln_a[i] } else { 0.0 };
                r[i] = if valid { qj[i] } else { f32::INFINITY };
            }
            for (a, t) in acc.iter_mut().zip(t) {
                *a += f64::from(t);
            }
            tt.copy_from_slice(&t);
            pp.copy_from_slice(&p);
            qq.copy_from_slice(&r);
        }
        let mut w = LANES;
        while w > 1 {
            w /= 2;
            for i in 0..w {
                acc[i] += acc[i + w];
            }
        }
        acc[0]
    }
}

impl TableOp for FillKernel<'_> {
    type Output = f64;
    #[inline(always)]
    fn run<T: Table16>(self, tab: T) -> f64 {
        if self.law.m2 {
            self.run_m::<T, true>(tab)
        } else {
            self.run_m::<T, false>(tab)
        }
    }
}

/// Fills `out` with the `n` UAVs of the annulus of `law` drawn from `key` at counters built
/// from `stream` (see [`AnnulusBuffers`]; `n` < 2³⁰) and returns the sum of their interference
/// terms; dispatched to the widest instruction set of `arch`.
pub(crate) fn annulus_fill(
    arch: pulp::Arch,
    law: &AnnulusLaw,
    key: &PhiloxKey,
    stream: [u32; 3],
    n: u32,
    out: &mut AnnulusBuffers,
) -> f64 {
    let len = (n as usize).div_ceil(LANES) * LANES;
    // Every entry below `len` is overwritten by the kernel: resizing is all it needs.
    out.term.resize(len, 0.0);
    out.power.resize(len, 0.0);
    out.q.resize(len, 0.0);
    dispatch_with_table(
        arch,
        FillKernel {
            law,
            key,
            stream,
            n,
            out,
        },
    )
}

/// The instruction sets the kernel can be run on, for the floor bench and the ISA-equality
/// tests (the engine itself always takes the widest, `pulp::Arch::new()`).
#[doc(hidden)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// No SIMD beyond the baseline (SSE2 on x86-64).
    Scalar,
    /// x86-v3: AVX2 + FMA (8 lanes of f32).
    V3,
    /// x86-v4: AVX-512 (16 lanes of f32).
    V4,
}

impl Isa {
    /// pulp's dispatcher for this set, `None` if the CPU lacks it.
    pub(crate) fn arch(self) -> Option<pulp::Arch> {
        match self {
            Self::Scalar => Some(pulp::Arch::Scalar),
            #[cfg(target_arch = "x86_64")]
            Self::V3 => pulp::x86::V3::try_new().map(pulp::Arch::V3),
            #[cfg(target_arch = "x86_64")]
            Self::V4 => pulp::x86::V4::try_new().map(pulp::Arch::V4),
            #[cfg(not(target_arch = "x86_64"))]
            _ => None,
        }
    }
}

/// The bare per-interferer work of the engine, exposed for `benches/floor.rs` only: Σ of the
/// terms of `n` interferers at the paper's defaults (λ = 16 /km², R = 3 km, U(50, 300) m,
/// α = 2.8, m = 2, u_k = 4), stream (0, 0, `stream`) of key `seed`, on `isa` (`None` if the CPU
/// lacks it). The engine calls the same kernel once per drop.
#[doc(hidden)]
pub fn floor_interference_sum(isa: Isa, seed: u64, stream: u32, n: u32) -> Option<f64> {
    let lambda_pi = 16e-6 * std::f64::consts::PI;
    let u_max = lambda_pi * 9e6;
    let (law, _) = AnnulusLaw::new(4.0, u_max - 4.0, lambda_pi, 50.0, 250.0, 2.8, true);
    let key = PhiloxKey::from_seed(seed);
    Some(interference_sum(isa.arch()?, &law, &key, [0, 0, stream], n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::ChaCha8Rng;
    use rand::{RngExt, SeedableRng};

    /// Distance in units in the last place (same-sign finite numbers: adjacent bit patterns).
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
        a.to_bits().abs_diff(b.to_bits()) as f64
    }

    #[test]
    fn ln_matches_std_to_two_ulp() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut xs: Vec<f64> = (0..200_000)
            .map(|_| {
                let e: f64 = rng.random_range(-700.0..700.0);
                rng.random_range(1.0..2.0) * e.exp2()
            })
            .collect();
        // Near 1, where relative error is hardest, and the reduction's √2 boundary.
        xs.extend((0..20_000).map(|i| 1.0 + (f64::from(i) - 10_000.0) * 1e-9));
        xs.extend(
            (0..2_000).map(|i| std::f64::consts::SQRT_2 * (1.0 + (f64::from(i) - 1e3) * 1e-15)),
        );
        xs.extend([
            1.0,
            f64::MIN_POSITIVE,
            f64::MAX,
            0.5,
            2.0,
            1e-300,
            2.5e3,
            9.1e6,
        ]);
        let mut ys = xs.clone();
        ln_in_place(pulp::Arch::new(), &mut ys);
        let mut worst = 0.0_f64;
        for (x, y) in xs.iter().zip(&ys) {
            let r = x.ln();
            // Near x = 1 the result is tiny: measure against an absolute ulp of ln near 1.
            let e = if r.abs() < 1e-3 {
                (y - r).abs() / (x.abs() * f64::EPSILON)
            } else {
                ulps(*y, r)
            };
            worst = worst.max(e);
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
        assert_eq!(ys[xs.len() - 8], 0.0, "ln 1 = 0 exactly");
    }

    #[test]
    fn exp_matches_std_to_two_ulp() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let mut xs: Vec<f64> = (0..200_000)
            .map(|_| rng.random_range(-708.0..709.78))
            .collect();
        xs.extend((0..20_000).map(|_| rng.random_range(-1.0..1.0)));
        xs.extend((0..20_000).map(|_| rng.random_range(-708.0..-700.0)));
        xs.extend([0.0, -708.0, 709.0, 709.5, 709.78, 1e-20, -1e-20]);
        let mut ys = xs.clone();
        exp_scaled_in_place(pulp::Arch::new(), &mut ys, 1.0);
        let (worst, at) = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (ulps(*y, x.exp()), *x))
            .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
        assert!(worst <= 2.0, "worst {worst} ulp at x = {at}");
        let mut edge = vec![-709.0, -1e4, 709.8, 1e4, f64::INFINITY];
        exp_scaled_in_place(pulp::Arch::new(), &mut edge, 1.0);
        assert_eq!(
            edge,
            vec![0.0, 0.0, f64::INFINITY, f64::INFINITY, f64::INFINITY]
        );
    }

    #[test]
    fn every_instruction_set_gives_the_same_bits() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let xs: Vec<f64> = (0..10_001).map(|_| rng.random_range(1e-3..1e7)).collect();
        let run = |arch| {
            let mut a = xs.clone();
            ln_in_place(arch, &mut a);
            exp_scaled_in_place(arch, &mut a, -1.4);
            a
        };
        let best = run(pulp::Arch::new());
        let scalar = run(pulp::Arch::Scalar);
        assert!(
            best.iter()
                .zip(&scalar)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }

    #[test]
    fn scaled_exp_is_exp_of_product() {
        let mut xs = vec![0.3, 7.0, 15.9];
        exp_scaled_in_place(pulp::Arch::new(), &mut xs, -1.4);
        for (y, x) in xs.iter().zip([0.3_f64, 7.0, 15.9]) {
            assert!(ulps(*y, (-1.4 * x).exp()) <= 2.0);
        }
    }

    #[test]
    fn philox_matches_the_random123_known_answers() {
        // Random123's tests/kat_vectors, the three `philox4x32 7` lines (counter, key, out):
        // the kernel's generator.
        let cases7: [([u32; 4], [u32; 2], [u32; 4]); 3] = [
            (
                [0; 4],
                [0; 2],
                [0x5f6f_b709, 0x0d89_3f64, 0x4f12_1f81, 0x4f73_0a48],
            ),
            (
                [u32::MAX; 4],
                [u32::MAX; 2],
                [0x5207_ddc2, 0x4516_5e59, 0x4d8e_e751, 0x8c52_f662],
            ),
            (
                [0x243f_6a88, 0x85a3_08d3, 0x1319_8a2e, 0x0370_7344],
                [0xa409_3822, 0x299f_31d0],
                [0x4dfc_caba, 0x190a_87f0, 0xc473_62ba, 0xb6b5_242a],
            ),
        ];
        for (ctr, [k0, k1], out) in cases7 {
            let key = PhiloxKey::from_seed(u64::from(k0) | (u64::from(k1) << 32));
            assert_eq!(key.block(ctr), out);
            assert_eq!(key.block_rounds::<7>(ctr), out);
        }
        // The three `philox4x32 10` lines: the same code with Random123's default rounds.
        let cases: [([u32; 4], [u32; 2], [u32; 4]); 3] = [
            (
                [0; 4],
                [0; 2],
                [0x6627_e8d5, 0xe169_c58d, 0xbc57_ac4c, 0x9b00_dbd8],
            ),
            (
                [u32::MAX; 4],
                [u32::MAX; 2],
                [0x408f_276d, 0x41c8_3b0e, 0xa20b_c7c6, 0x6d54_51fd],
            ),
            (
                [0x243f_6a88, 0x85a3_08d3, 0x1319_8a2e, 0x0370_7344],
                [0xa409_3822, 0x299f_31d0],
                [0xd16c_fe09, 0x94fd_cceb, 0x5001_e420, 0x2412_6ea1],
            ),
        ];
        for (ctr, [k0, k1], out) in cases {
            let key = PhiloxKey::from_seed(u64::from(k0) | (u64::from(k1) << 32));
            assert_eq!(key.block_rounds::<10>(ctr), out);
        }
    }

    /// The three log tables against their definition, recomputed here in f64 from the cell
    /// bounds; and every cell's |r| = |z·invc − 1| < 0.04 (the polynomial's range).
    #[test]
    fn log_tables_are_what_their_definition_says() {
        for i in 0..16u32 {
            let lo = f64::from(f32::from_bits(LN_OFF + i * (1 << 19)));
            let hi = f64::from(f32::from_bits(LN_OFF + (i + 1) * (1 << 19)));
            let invc = if lo <= 1.0 && 1.0 < hi {
                1.0f32
            } else {
                (2.0 / (lo + hi)) as f32
            };
            let inv = f64::from(invc);
            assert_eq!(
                LN_TABLES.invc[i as usize].to_bits(),
                invc.to_bits(),
                "invc {i}"
            );
            let logc = (-inv.ln() + 0.0) as f32;
            let log2c = (-inv.log2() + 0.0) as f32;
            assert_eq!(
                LN_TABLES.logc[i as usize].to_bits(),
                logc.to_bits(),
                "logc {i}"
            );
            assert_eq!(
                LN_TABLES.log2c[i as usize].to_bits(),
                log2c.to_bits(),
                "log2c {i}"
            );
            for z in [lo, hi] {
                assert!(
                    (z * inv - 1.0).abs() < 0.04,
                    "cell {i}: r = {}",
                    z * inv - 1.0
                );
            }
        }
    }

    /// The table logarithm against std's f64 `ln`/`log2`, within the bounds derived in
    /// docs/performance.md ("Session 7"): |ln̂ x − ln x| ≤ 0.87u + u·|ln x| and, for the path's
    /// (k, l) split, |l̂ − (log₂ x − k)| ≤ 0.69u with |l| ≤ ½ (u = 2⁻²⁴); on random normal
    /// floats of every exponent, near 1, at every cell boundary, and on products of two
    /// kernel uniforms (the gains' arguments).
    #[test]
    fn table_ln_is_within_its_bound() {
        let u = 1.0 / 16_777_216.0;
        let mut rng = ChaCha8Rng::seed_from_u64(18);
        let mut xs: Vec<f32> = (0..200_000)
            .map(|_| f32::from_bits(rng.random_range(0x0080_0000..0x7f80_0000u32)))
            .collect();
        xs.extend((0..20_000).map(|i| 1.0 + (i as f32 - 10_000.0) * 1e-6));
        for i in 0..=16u32 {
            for d in -3..=3i32 {
                let b = (LN_OFF + i * (1 << 19)).wrapping_add_signed(d);
                xs.extend([
                    f32::from_bits(b),
                    f32::from_bits(b) * 1024.0,
                    f32::from_bits(b) / 1e20,
                ]);
            }
        }
        xs.extend((0..50_000).map(|_| unit_f32(rng.random()) * unit_f32(rng.random())));
        xs.extend([1.0, 2.0, 0.5, f32::MIN_POSITIVE, f32::MAX, 1e-20]);
        xs.resize(xs.len().div_ceil(LANES) * LANES, 1.0);
        let (mut worst_ln, mut worst_l) = (0.0f64, 0.0f64);
        for c in xs.chunks_exact(LANES) {
            let x: [f32; LANES] = std::array::from_fn(|i| c[i]);
            let ln = ln_lanes(ScalarTable, &x);
            let (kf, l) = log2_parts_lanes(ScalarTable, &x);
            for i in 0..LANES {
                let xf = f64::from(x[i]);
                let e = (f64::from(ln[i]) - xf.ln()).abs();
                let bound = 0.87 * u + u * xf.ln().abs();
                assert!(e <= bound, "ln {:e}: error {e:e} > {bound:e}", x[i]);
                worst_ln = worst_ln.max(e / bound);
                let l_ref = xf.log2() - f64::from(kf[i]);
                assert!(l_ref.abs() <= 0.5 + 1e-7, "x = {:e}: l = {l_ref}", x[i]);
                let e = (f64::from(l[i]) - l_ref).abs();
                assert!(e <= 0.69 * u, "log2 {:e}: error {e:e}", x[i]);
                worst_l = worst_l.max(e / u);
            }
        }
        eprintln!("worst ln error / bound {worst_ln:.3}, worst l error {worst_l:.3} u");
    }

    /// Random drop geometries, exponents, height bands and m for the kernel tests.
    fn laws(rng: &mut ChaCha8Rng) -> Vec<(f64, f64, f64, f64, f64, f64, bool)> {
        let mut v = Vec::new();
        for &alpha in &[2.0, 2.8, 4.0, 6.0, 10.0] {
            for _ in 0..6 {
                let lambda_pi = 10f64.powf(rng.random_range(-11.0..-2.5)) * std::f64::consts::PI;
                let u_k = rng.random_range(1e-3..20.0);
                let rest = rng.random_range(1.0..2000.0);
                let h_min = [0.0, 1.0, 50.0, 300.0][rng.random_range(0..4usize)];
                let h_span = [0.0, 250.0, 5000.0][rng.random_range(0..3usize)];
                v.push((
                    u_k,
                    rest,
                    lambda_pi,
                    h_min,
                    h_span,
                    alpha,
                    rng.random::<bool>(),
                ));
            }
        }
        v
    }

    /// The kernel against an independent f64 computation (std `powf`/`ln` on the exact 32-bit
    /// midpoints of the same Philox words), within the error bound derived in
    /// docs/performance.md: |Î − I| ≤ ε₁(α)·I + ε₂·P, ε₁ = (15·α/2 + 8)·2⁻²⁴, ε₂ = 4·2⁻²⁴,
    /// P = Σ q^{−α/2} (the sum with unit gains).
    #[test]
    fn kernel_is_within_its_error_bound_of_an_f64_reference() {
        let mut rng = ChaCha8Rng::seed_from_u64(15);
        let unit = |x: u32| (f64::from(x) + 0.5) / 4_294_967_296.0;
        let mut worst_term = 0.0f64;
        for (u_k, rest, lambda_pi, h_min, h_span, alpha, m2) in laws(&mut rng) {
            let (law, d0sq) = AnnulusLaw::new(u_k, rest, lambda_pi, h_min, h_span, alpha, m2);
            let key = PhiloxKey::from_seed(rng.random());
            let stream = [rng.random(), rng.random(), rng.random()];
            let n = rng.random_range(1..3000u32);
            let got = interference_sum(pulp::Arch::new(), &law, &key, stream, n);
            let (mut i_ref, mut p_ref) = (0.0, 0.0);
            for j in 0..n {
                let w = key.block([j, stream[0], stream[1], stream[2]]);
                let h = h_min + h_span * unit(w[1]);
                let d2 = (u_k + rest * unit(w[0])) / lambda_pi + h * h;
                let path = (d2 / d0sq).powf(-alpha / 2.0);
                let g = if m2 {
                    -(unit(w[2]) * unit(w[3])).ln()
                } else {
                    -unit(w[2]).ln()
                };
                let t = f64::from(law.term(w));
                if t > 1e-30 {
                    worst_term = worst_term.max((t - path * g).abs() / (path * (g + 0.25)));
                }
                i_ref += path * g;
                p_ref += path;
            }
            let eps1 = (15.0 * alpha / 2.0 + 8.0) / 16_777_216.0;
            let eps2 = 4.0 / 16_777_216.0;
            let err = (got - i_ref).abs();
            assert!(
                err <= eps1 * i_ref + eps2 * p_ref,
                "α = {alpha}, n = {n}: |Î − I| = {err:e}, I = {i_ref:e}, P = {p_ref:e}"
            );
        }
        eprintln!("worst per-term error / (path·(G + ¼)): {worst_term:e}");
    }

    /// The all-scheme kernel's buffers against an independent f64 computation from the same
    /// Philox words (std `powf`/`ln` on the exact 32-bit midpoints), per UAV within the per-term
    /// bound of the fast kernel (ε₁(α)·path·(G + ¼), see docs/performance.md), and its buffers and
    /// sum bit-identical on every instruction set; the sum is the sum of the term buffer.
    #[test]
    fn annulus_fill_matches_an_f64_reference_and_is_isa_independent() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let unit = |x: u32| (f64::from(x) + 0.5) / 4_294_967_296.0;
        let sets: Vec<pulp::Arch> = [Isa::Scalar, Isa::V3, Isa::V4]
            .iter()
            .filter_map(|i| i.arch())
            .collect();
        assert!(sets.len() >= 2, "this test needs SIMD to compare against");
        for (u_k, rest, lambda_pi, h_min, h_span, alpha, m2) in laws(&mut rng) {
            let (law, d0sq) = AnnulusLaw::new(u_k, rest, lambda_pi, h_min, h_span, alpha, m2);
            let key = PhiloxKey::from_seed(rng.random());
            let stream = [rng.random(), rng.random(), rng.random()];
            let n = rng.random_range(0..2000u32);
            let mut out = AnnulusBuffers::default();
            let total = annulus_fill(sets[0], &law, &key, stream, n, &mut out);
            let eps1 = (15.0 * alpha / 2.0 + 8.0) / 16_777_216.0;
            let mut sum = 0.0;
            for j in 0..n as usize {
                let w = key.block([j as u32, stream[0], stream[1], stream[2]]);
                let v = key.block([
                    EXTRA_COUNTER + j as u32 / 2,
                    stream[0],
                    stream[1],
                    stream[2],
                ]);
                let h = h_min + h_span * unit(w[1]);
                let d2 = (u_k + rest * unit(w[0])) / lambda_pi + h * h;
                let path = (d2 / d0sq).powf(-alpha / 2.0);
                let (g, a) = if m2 {
                    let av = if j % 2 == 0 {
                        [v[0], v[1]]
                    } else {
                        [v[2], v[3]]
                    };
                    (
                        -(unit(w[2]) * unit(w[3])).ln(),
                        -(unit(av[0]) * unit(av[1])).ln(),
                    )
                } else {
                    (-unit(w[2]).ln(), -unit(w[3]).ln())
                };
                let (t, p, q) = (
                    f64::from(out.term[j]),
                    f64::from(out.power[j]),
                    f64::from(out.q[j]),
                );
                if path > 1e-30 {
                    assert!((t - path * g).abs() <= eps1 * path * (g + 0.25), "term {j}");
                    assert!(
                        (p - path * a).abs() <= eps1 * path * (a + 0.25),
                        "power {j}"
                    );
                }
                assert!((q - d2 / d0sq).abs() <= 11.0 / 16_777_216.0 * q, "q {j}");
                sum += t;
            }
            assert!((total - sum).abs() <= 1e-12 * sum, "{total} vs {sum}");
            for &arch in &sets[1..] {
                let mut other = AnnulusBuffers::default();
                let t2 = annulus_fill(arch, &law, &key, stream, n, &mut other);
                assert_eq!(t2.to_bits(), total.to_bits());
                let bits = |b: &[f32]| b.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&other.term), bits(&out.term));
                assert_eq!(bits(&other.power), bits(&out.power));
                assert_eq!(bits(&other.q), bits(&out.q));
            }
        }
    }

    #[test]
    fn kernel_gives_the_same_bits_on_every_instruction_set() {
        let mut rng = ChaCha8Rng::seed_from_u64(16);
        let sets: Vec<pulp::Arch> = [Isa::Scalar, Isa::V3, Isa::V4]
            .iter()
            .filter_map(|i| i.arch())
            .collect();
        assert!(sets.len() >= 2, "this test needs SIMD to compare against");
        for (u_k, rest, lambda_pi, h_min, h_span, alpha, m2) in laws(&mut rng) {
            let (law, _) = AnnulusLaw::new(u_k, rest, lambda_pi, h_min, h_span, alpha, m2);
            let key = PhiloxKey::from_seed(rng.random());
            // Every tail length: 0–3 full steps after the blocks, with and without a partial one.
            for n in [
                0, 1, 15, 16, 17, 31, 32, 47, 48, 63, 64, 65, 79, 111, 127, 448, 449, 1000,
            ] {
                let bits: Vec<u64> = sets
                    .iter()
                    .map(|&a| interference_sum(a, &law, &key, [7, 1, 0], n).to_bits())
                    .collect();
                assert!(bits.iter().all(|&b| b == bits[0]), "n = {n}: {bits:x?}");
                // One 16-lane step at a time, no blocks: the kernel's two-stage blocks must
                // give these bits (each lane adds its terms in the order of j).
                let mut acc = [0.0f64; LANES];
                for b in 0..n.div_ceil(LANES as u32) {
                    let t = law.terms(ScalarTable, &blocks(&key, b * LANES as u32, [7, 1, 0]));
                    for (i, (a, t)) in acc.iter_mut().zip(t).enumerate() {
                        if b * LANES as u32 + (i as u32) < n {
                            *a += f64::from(t);
                        }
                    }
                }
                let mut w = LANES;
                while w > 1 {
                    w /= 2;
                    for i in 0..w {
                        acc[i] += acc[i + w];
                    }
                }
                assert_eq!(acc[0].to_bits(), bits[0], "n = {n}: blocks vs steps");
            }
        }
    }
}
