//! The Abate–Whitt Euler inversion of Laplace transforms (default sum, checked sum, longer
//! sums) and the integer-m Ψ terms at all Euler abscissae in one pass (pulp's run-time SIMD
//! dispatch, the same bits on every instruction set).

use num_complex::Complex64;

/// The Euler inversion's damping parameter A (discretisation error ≈ e^{−A}).
pub const EULER_A: f64 = 20.0;

/// The number of transform terms beyond the first that the Euler inversion sums (n + m).
pub const EULER_TERMS: usize = 26;

/// The largest |s| at which [`euler_inversion`] evaluates the transform for f(t):
/// s_k = (A + 2kπi)/(2t), k ≤ [`EULER_TERMS`], so |s| ≤ (A/2 + π·EULER_TERMS)/t; one more π is
/// added as a margin. (The exact route sizes its Laplace table with this.)
pub fn euler_max_abs_s(t: f64) -> f64 {
    (EULER_A / 2.0 + std::f64::consts::PI * (EULER_TERMS as f64 + 1.0)) / t
}

/// Abate–Whitt Euler algorithm: f(t) from its Laplace transform f̂(s), t > 0.
///
/// f(t) ≈ e^{A/2}/t · [½Re f̂(A/2t) + Σ_{k≥1} (−1)^k Re f̂((A + 2kπi)/2t)] with the alternating
/// series accelerated by binomial (Euler) averaging of partial sums n..n+m. With A = 20
/// ([`EULER_A`]), n = 15, m = 11 ([`EULER_TERMS`] = n + m) the discretisation error is
/// ≈ e^{−A} ≈ 2e-9 times sup|f| and round-off ≈ e^{A/2}·ε ≈ 5e-12: use it for bounded f
/// (a CDF: f̂(s) = L(s)/s); ~1e-8 absolute. The transform is evaluated only at
/// |s| ≤ [`euler_max_abs_s`]`(t)`, which callers that tabulate f̂ must cover.
pub fn euler_inversion(fhat: impl Fn(Complex64) -> Complex64, t: f64) -> f64 {
    let s = euler_abscissae(t);
    let re: [f64; EULER_POINTS] = std::array::from_fn(|k| fhat(s[k]).re);
    euler_combine(&re, t)
}

/// The number of abscissae of [`euler_inversion`]: s_k for k = 0..=[`EULER_TERMS`].
pub const EULER_POINTS: usize = EULER_TERMS + 1;

/// The abscissae s_k = (A + 2kπi)/(2t), k = 0..=[`EULER_TERMS`] (units 1/[t]), at which
/// [`euler_inversion`] evaluates the transform for f(t), t > 0. For a fixed t they are affine
/// in k (real part A/2t, imaginary part kπ/t): callers that evaluate a transform at all of
/// them at once can share the work that does not depend on k (the exact route's table).
pub fn euler_abscissae(t: f64) -> [Complex64; EULER_POINTS] {
    let x = EULER_A / (2.0 * t);
    let h = std::f64::consts::PI / t;
    std::array::from_fn(|k| Complex64::new(x, h * k as f64))
}

/// f(t) from `re_fhat[k]` = Re f̂(s_k) at the abscissae of [`euler_abscissae`]`(t)`: the
/// alternating sum and the binomial averaging of [`euler_inversion`] (which is this applied to
/// f̂ at those points; the same arithmetic, so the same bits, and the same accuracy, ~1e-8
/// absolute for a bounded f).
pub fn euler_combine(re_fhat: &[f64; EULER_POINTS], t: f64) -> f64 {
    const A: f64 = EULER_A;
    const N: usize = 15;
    const M: usize = EULER_TERMS - N;
    let mut partial = [0.0f64; N + M + 1];
    alternating_partial_sums(re_fhat, &mut partial);
    (A / 2.0).exp() / t * binomial_average(&partial, N, M)
}

/// The partial sums S_k = ½·re[0] + Σ_{j=1}^{k} (−1)^j·re[j] of the Euler series, k < out.len()
/// (≤ re.len()).
fn alternating_partial_sums(re: &[f64], out: &mut [f64]) {
    let mut sum = 0.5 * re[0];
    for (k, slot) in out.iter_mut().enumerate() {
        if k > 0 {
            let term = re[k];
            sum += if k % 2 == 0 { term } else { -term };
        }
        *slot = sum;
    }
}

/// The binomial (Euler) average 2^{−m}·Σ_{j=0}^{m} C(m, j)·S_{n+j} of the partial sums
/// `partial` (S_0, S_1, …; needs n + m + 1 of them).
fn binomial_average(partial: &[f64], n: usize, m: usize) -> f64 {
    let mut avg = 0.0;
    let mut binom = 1.0;
    for j in 0..=m {
        if j > 0 {
            binom *= (m + 1 - j) as f64 / j as f64;
        }
        avg += binom * partial[n + j];
    }
    avg / 2f64.powi(m as i32)
}

/// [`euler_combine`] (the same bits) and an estimate of its truncation error from the
/// differences of the binomial averages over the partial sums N..N + M, N − 1.., N − 2..,
/// N − 3.. (n = 15, m = 11; [`convergence_estimate`]), times e^{A/2}/t — Abate & Whitt's
/// check of the Euler sum's convergence. It does
/// not contain the discretisation error (≈ e^{−A}·sup|f| ≈ 2e-9). Small where f̂ decays fast
/// along the Bromwich line; large (1e-4…1e-2 for a CDF) where f has a feature narrower than
/// ~1/10 of t, e.g. the CDF of an interference concentrated about its mean.
pub(crate) fn euler_combine_checked(re_fhat: &[f64; EULER_POINTS], t: f64) -> (f64, f64) {
    const N: usize = 15;
    const M: usize = EULER_TERMS - N;
    let mut partial = [0.0f64; N + M + 1];
    alternating_partial_sums(re_fhat, &mut partial);
    let scale = (EULER_A / 2.0).exp() / t;
    // The same expression as `euler_combine`'s: the same bits.
    let value = scale * binomial_average(&partial, N, M);
    (value, convergence_estimate(&partial, N, M, scale, value))
}

/// The largest of the last three differences of successive binomial averages
/// |E_n − E_{n−1}|, |E_{n−1} − E_{n−2}|, |E_{n−2} − E_{n−3}| (times `scale`): one difference alone
/// can pass through 0 where the error oscillates (it missed 1–20 of ~500 points with errors
/// above 1e-6 per case of concentrated interference; three missed none).
fn convergence_estimate(partial: &[f64], n: usize, m: usize, scale: f64, value: f64) -> f64 {
    let e: [f64; 3] = std::array::from_fn(|j| scale * binomial_average(partial, n - 1 - j, m));
    (value - e[0])
        .abs()
        .max((e[0] - e[1]).abs())
        .max((e[1] - e[2]).abs())
}

/// The Euler inversion with `n` + `m` transform terms beyond the first (Re f̂ at s_k =
/// (A + 2kπi)/(2t), k = 0..=n + m, in `re_fhat`) and its truncation estimate as in
/// [`euler_combine_checked`]. For features of f narrower than the
/// 26-term default resolves; the same discretisation error e^{−A}. `re_fhat` holds
/// n + m + 1 values and n ≥ 3 (the callers' contract, checked by a debug assertion).
pub(crate) fn euler_combine_long(re_fhat: &[f64], t: f64, n: usize, m: usize) -> (f64, f64) {
    debug_assert!(n >= 3 && re_fhat.len() == n + m + 1);
    let mut partial = vec![0.0; re_fhat.len()];
    alternating_partial_sums(re_fhat, &mut partial);
    let scale = (EULER_A / 2.0).exp() / t;
    let value = scale * binomial_average(&partial, n, m);
    (value, convergence_estimate(&partial, n, m, scale, value))
}

/// 1 − (1 + z)^{−m} for integer m ≥ 1 and Re z ≥ 0 as z·r·Σ_{j<m} r^j, r = 1/(1 + z):
/// |r| ≤ 1 and |z·r| ≤ 1, no cancellation (the sum is ≈ m for small z, ≈ 1 for large z),
/// relative rounding ≈ m·ε; |1 + z|² is scaled first beyond 1e300 (|z| ≳ 1e150). The
/// Nakagami-m interferer's term of the log-Laplace functional of a PPP, Ψ(s) = Σ jac·this(s·p).
pub(crate) fn integer_m_term(z: Complex64, mi: u32) -> Complex64 {
    let one = Complex64::new(1.0, 0.0);
    let d = one + z;
    let n2 = d.norm_sqr();
    let r = if n2 < 1e300 {
        d.conj() / n2
    } else {
        let a = d.norm().recip();
        d.conj() * a * a
    };
    let mut geo = one;
    let mut pow = one;
    for _ in 1..mi {
        pow *= r;
        geo += pow;
    }
    z * r * geo
}

/// Adds jac·[`integer_m_term`](s_k·p, m) to (`re`[k], `im`[k]) at every Euler abscissa
/// s_k = x + i·k·h ([`euler_abscissae`]: x = A/2t, h = π/t) in one pass: z_k = s_k·p is affine
/// in k, so r_k = 1/(1 + z_k) = (a − i·b·k)/(a² + b²k²) with a = 1 + x·p, b = h·p, and the
/// k-loops are straight-line arithmetic over arrays (vectorised by the compiler). The same
/// sums as [`integer_m_term`] per k up to the order of a few products (relative ~1e-15); a node
/// whose |1 + z_k|² could reach 1e300 is done per k by [`integer_m_term`] (its scaling).
/// One node; [`add_integer_m_euler_terms_nodes`] does a slice of nodes with the same bits.
#[cfg(test)]
pub(crate) fn add_integer_m_euler_terms(
    acc: (&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS]),
    xh: (f64, f64),
    node: (f64, f64),
    mi: u32,
) {
    add_integer_m_euler_terms_nodes(acc, xh, std::slice::from_ref(&node), mi);
}

/// [`add_integer_m_euler_terms`] for every node (jac, p) of `nodes`, in order (the sums
/// in `re`, `im` accumulate node by node, so the bits equal those of calling it per node).
///
/// Why a slice: the baseline x86-64 target has only 2-lane SSE2 vectors; under pulp's
/// run-time dispatch (detected once per slice, not per node) the same loops are compiled for
/// AVX2 (4 lanes) or AVX-512 (8 lanes) where the CPU has them, over [`EULER_LANES`] = 32
/// lanes (the 27 abscissae padded: no remainder loops). Rust never contracts a·b + c into an
/// FMA, and the lane operations (+, −, ×, ÷) are IEEE-correctly rounded whatever the vector
/// width, so every instruction set gives the same bits (tested:
/// `tests::euler_terms_paths_agree_bitwise`): results do not depend on the CPU.
#[cfg(test)]
pub(crate) fn add_integer_m_euler_terms_nodes(
    acc: (&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS]),
    xh: (f64, f64),
    nodes: &[(f64, f64)],
    mi: u32,
) {
    euler_terms_on(pulp::Arch::new(), acc, (xh.0, xh.1, 0.0), nodes, mi);
}

/// [`add_integer_m_euler_terms_nodes`] at the abscissae s_{off+k} = x + i(off + k)·h,
/// k = 0..[`EULER_POINTS`] (a later block of a longer Euler sum; `off` = 0 gives the same bits
/// as [`add_integer_m_euler_terms_nodes`]: k + 0.0 is exact).
pub(crate) fn add_integer_m_euler_terms_nodes_from(
    acc: (&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS]),
    (x, h, off): (f64, f64, f64),
    nodes: &[(f64, f64)],
    mi: u32,
) {
    euler_terms_on(pulp::Arch::new(), acc, (x, h, off), nodes, mi);
}

/// [`add_integer_m_euler_terms_nodes`] on the instruction set `arch` (the tests run each).
pub(super) fn euler_terms_on(
    arch: pulp::Arch,
    (re, im): (&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS]),
    xh: (f64, f64, f64),
    nodes: &[(f64, f64)],
    mi: u32,
) {
    arch.dispatch(EulerTerms {
        re,
        im,
        xh,
        nodes,
        mi,
    });
}

/// The arguments of [`euler_terms_nodes`] as a pulp operation: `with_simd` is monomorphised
/// per instruction set `S`, so each gets its own copy of the loops compiled with its features
/// (a plain closure was compiled once, without them).
struct EulerTerms<'a> {
    re: &'a mut [f64; EULER_POINTS],
    im: &'a mut [f64; EULER_POINTS],
    xh: (f64, f64, f64),
    nodes: &'a [(f64, f64)],
    mi: u32,
}

impl pulp::WithSimd for EulerTerms<'_> {
    type Output = ();
    // `inline(always)` is what compiles the loops inside pulp's target-feature function (out
    // of line they run without AVX: measured, see docs/performance.md).
    #[allow(clippy::inline_always)]
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        euler_terms_nodes(self.re, self.im, self.xh, self.nodes, self.mi);
    }
}

/// [`EULER_POINTS`] rounded up to a multiple of 8 (f64 lanes of an AVX-512 vector): the
/// length of the k-loops of [`euler_terms_body`]; lanes k ≥ [`EULER_POINTS`] are computed and
/// dropped (|b·k| grows by at most 31/26 over the last used lane, far from overflow under the
/// 1e300 guard, and their values never reach the sums).
const EULER_LANES: usize = EULER_POINTS.div_ceil(8) * 8;

/// The node loop of [`add_integer_m_euler_terms_nodes`]: the sums are carried in padded
/// [`EULER_LANES`] arrays (so that the accumulation loop has no remainder either; the padded
/// lanes start at 0 and are dropped) and copied back once. Each sum is still re[k] + node₁ +
/// node₂ + … in node order, so the bits equal those of one call per node.
/// `inline(always)` so that each instruction set of the dispatch compiles its own copy.
#[allow(clippy::inline_always)]
#[inline(always)]
fn euler_terms_nodes(
    re: &mut [f64; EULER_POINTS],
    im: &mut [f64; EULER_POINTS],
    xh: (f64, f64, f64),
    nodes: &[(f64, f64)],
    mi: u32,
) {
    let (mut sr, mut si) = ([0.0f64; EULER_LANES], [0.0f64; EULER_LANES]);
    sr[..EULER_POINTS].copy_from_slice(re);
    si[..EULER_POINTS].copy_from_slice(im);
    for &node in nodes {
        euler_terms_body(&mut sr, &mut si, xh, node, mi);
    }
    re.copy_from_slice(&sr[..EULER_POINTS]);
    im.copy_from_slice(&si[..EULER_POINTS]);
}

/// One node of [`add_integer_m_euler_terms`] on padded sums (lanes k ≥ [`EULER_POINTS`]
/// receive junk that is dropped); `inline(always)` for the callers' target features.
#[allow(clippy::inline_always)]
#[inline(always)]
fn euler_terms_body(
    re: &mut [f64; EULER_LANES],
    im: &mut [f64; EULER_LANES],
    (x, h, off): (f64, f64, f64),
    (jac, p): (f64, f64),
    mi: u32,
) {
    const K: usize = EULER_POINTS;
    const L: usize = EULER_LANES;
    let zr = x * p;
    let a = 1.0 + zr;
    let b = h * p;
    let top = b * ((K - 1) as f64 + off);
    if a * a + top * top >= 1e300 {
        for k in 0..K {
            let v = integer_m_term(Complex64::new(x, h * (k as f64 + off)) * p, mi) * jac;
            re[k] += v.re;
            im[k] += v.im;
        }
        return;
    }
    let (mut rr, mut ri) = ([0.0f64; L], [0.0f64; L]);
    let mut zi = [0.0f64; L];
    for k in 0..L {
        let bk = b * (k as f64 + off);
        let inv = 1.0 / (a * a + bk * bk);
        zi[k] = bk;
        rr[k] = a * inv;
        ri[k] = -bk * inv;
    }
    // geo_k = Σ_{j<m} r_k^j.
    let (mut gr, mut gi) = ([1.0f64; L], [0.0f64; L]);
    let (mut pr, mut pi) = ([1.0f64; L], [0.0f64; L]);
    for _ in 1..mi {
        for k in 0..L {
            let (nr, ni) = (pr[k] * rr[k] - pi[k] * ri[k], pr[k] * ri[k] + pi[k] * rr[k]);
            pr[k] = nr;
            pi[k] = ni;
            gr[k] += nr;
            gi[k] += ni;
        }
    }
    // += jac·(z_k·r_k)·geo_k.
    for k in 0..L {
        let (qr, qi) = (zr * rr[k] - zi[k] * ri[k], zr * ri[k] + zi[k] * rr[k]);
        re[k] += (qr * gr[k] - qi * gi[k]) * jac;
        im[k] += (qr * gi[k] + qi * gr[k]) * jac;
    }
}
