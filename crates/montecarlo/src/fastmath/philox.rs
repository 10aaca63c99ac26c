//! Philox4x32-7, the counter-based generator of the interferer kernel (Salmon, Moraes, Dror &
//! Shaw, "Parallel random numbers: as easy as 1, 2, 3", SC 2011; bit-exact with Random123's
//! `philox4x32_R`): one block per interferer, counter = (interferer, drop within the chunk,
//! chunk), key from the seed — seekable and independent of the thread count. Seven rounds, the
//! fewest that Salmon et al. found Crush-resistant for every counter and key pattern they tested
//! (Random123's default ten cost ≈ 12 % of the kernel for margin against unknown weaknesses).
//! Also the f32 uniforms the kernel makes of its words.

#![allow(clippy::inline_always)]

/// Philox4x32 multipliers and Weyl key increments (Salmon et al., "Parallel random numbers: as
/// easy as 1, 2, 3", SC 2011; the constants of Random123).
pub(super) const PHILOX_M0: u64 = 0xD251_1F53;
pub(super) const PHILOX_M1: u64 = 0xCD9E_8D57;
pub(super) const PHILOX_W0: u32 = 0x9E37_79B9;
pub(super) const PHILOX_W1: u32 = 0xBB67_AE85;
/// Rounds of Philox4x32 the kernel uses: 7, the fewest that Salmon et al. (SC 2011, Table 2)
/// found Crush-resistant (SmallCrush, Crush and BigCrush passed for every counter and key
/// pattern they tested, including counters incremented in one word, as ours are); Random123's
/// default 10 adds three rounds of margin against unknown weaknesses, which costs ≈ 12 % of the
/// kernel here.
pub(super) const PHILOX_ROUNDS: usize = 7;
/// Round keys kept: enough for Random123's 10-round variant too (the known-answer tests check
/// both, through the same code).
pub(super) const PHILOX_MAX_ROUNDS: usize = 10;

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
    pub(super) fn block_rounds<const R: usize>(&self, ctr: [u32; 4]) -> [u32; 4] {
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
pub(super) fn unit_f32(x: u32) -> f32 {
    const INV: f32 = 1.0 / 65_536.0;
    let hi = ((x >> 16) as i32) as f32;
    let lo = ((x & 0xffff) as i32) as f32;
    (hi + (lo + 0.5) * INV) * INV
}

/// 1.5·2²³: adding it rounds an f32 of magnitude < 2²² to the nearest integer.
pub(super) const ROUND32: f32 = 12_582_912.0;
