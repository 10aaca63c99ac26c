//! The interferer kernel of the proposed scheme's fast path: per interferer one Philox4x32-7
//! block, the arithmetic in f32 over 16 logical lanes with 16 f64 partial sums whatever the
//! instruction set (scalar, AVX2, AVX-512 give the same bits), in blocks of four 16-lane steps
//! (words first, then logarithms and powers: independent chains side by side). Polynomials and
//! products use `mul_add` (one rounding instead of two; the scalar fallback calls libm's
//! correctly rounded `fmaf`, slow but bit-identical).
//!
//! **Error bound** (u = 2⁻²⁴). The kernel works relative to the nearest possible interferer,
//! d₀² = u_k/(λπ) + h_min²: q = d²/d₀² = A + B·U₁ + h²·C ≥ 1, so every term lies in (0, G] and
//! no valid network over- or underflows f32 (terms below 2⁻¹²⁵ of the nearest possible one are
//! 0). Per term t = q^{−α/2}·G (a fused operation rounds once where this counts two):
//! - each uniform is rounded once (relative ≤ u); q is a sum of positive products of rounded
//!   factors: relative error ≤ 11u;
//! - q^{−α/2} = 2^{−(α/2)·log₂ q}: α/2 = a_hi + a_lo with a_hi of 12 bits, so a_hi·k (k the
//!   exponent of q) is exact and its integer part is split off exactly; the reduced exponent
//!   r ∈ [−½, ½] carries an absolute error ≤ (1.5·α/2 + 2)u (with the table logarithm's
//!   |l̂ − l| ≤ 0.69u, [`super::table_ln`]); `exp2`'s polynomial adds ≤ 1.7e−7 ≈ 3u; the power of
//!   two is exact. With the (α/2)·11u from q: relative error of the path term ≤ (12.1·α/2 + 5)u;
//! - G = −ln(U₃U₄): the product's relative error ≤ 3u is an absolute error ≤ 3u on G; the
//!   logarithm adds ≤ 0.87u + u·G: |Ĝ − G| ≤ 4u + 2u·G;
//! - the product path·G (u) and the f64 sums (2⁻⁵³ per addition) complete it:
//!
//!   **|Î − I| ≤ ε₁(α)·I + ε₂·P**, ε₁ = (15·α/2 + 8)·u, ε₂ = 4u, P = Σ q^{−α/2}·d₀^{−α}.
//!
//! At α = 2.8: ε₁ = 29u = 1.73e−6, ε₂ = 2.4e−7. Test
//! `kernel_is_within_its_error_bound_of_an_f64_reference`: 30 random geometries for each
//! α ∈ {2, 2.8, 4, 6, 10} (λ from 10⁻¹¹ to 3·10⁻³ /m², heights 0–5 300 m, m = 1 and 2, up to
//! 3 000 interferers) against std `powf`/`ln` in f64 on the exact midpoints of the same words.
//!
//! **Bias of coverage and rate.** 1{S/Î > γ} can differ from 1{S/I > γ} only when
//! |ln(SIR/γ)| ≤ δ with δ ≤ ε₁ + ε₂·P/I (+ O(δ²)); the coverage bias at γ is at most
//! 2δ·sup f_{ln SIR}. At the defaults (density of ln SIR ≈ 0.5 per neper between 0 and 5 dB,
//! P/I ≈ ½) that is ≤ 2·(1.73e−6 + 1.2e−7)·0.6 ≈ **2.2e−6** per coverage point, a thousand times
//! below the tests' 4σ at 10⁶ drops; the rate's bias is ≤ E[δ] ≈ 2e−6 nats. Not proven: a bound
//! on the tail of P/I (it enters only through ε₂, so P/I would have to exceed ≈ 10 to double
//! the bound).

#![allow(clippy::inline_always)]

use super::philox::{LANES, PhiloxKey, ROUND32, unit_f32};
use super::table_ln::{
    Table16, TableOp, dispatch_with_table, exp2_reduced_f32, ln_lanes, log2_parts_lanes,
};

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
    pub(super) fn terms<T: Table16>(&self, tab: T, w: &[[u32; LANES]; 4]) -> [f32; LANES] {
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
    pub(super) fn term(&self, w: [u32; 4]) -> f32 {
        self.terms(super::table_ln::ScalarTable, &w.map(|x| [x; LANES]))[0]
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
pub(super) fn blocks(key: &PhiloxKey, base: u32, stream: [u32; 3]) -> [[u32; LANES]; 4] {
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
pub(super) struct InterferenceKernel<'a> {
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
pub(super) const EXTRA_COUNTER: u32 = 1 << 31;

/// The all-scheme kernel: for each UAV j of the annulus its q, its interference term and its
/// received power, from the Philox block of counter (j, `stream`) (words: position, height,
/// G's uniform(s), and for m = 1 A's uniform); for m = 2 A's two uniforms are half of the block
/// of counter (2³¹ + ⌊j/2⌋, `stream`) (1.5 blocks per UAV instead of 2). Returns Σ_j terms, summed as in
/// [`interference_sum`] (16 f64 lanes, fixed tree: the same bits on every instruction set).
pub(super) struct FillKernel<'a> {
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
