//! The analytic moments M_b(θ) = E[P_s(θ | Φ)^b] of the conditional success probability.
//!
//! **The closed k = 1 form** (the paper's channel, one serving UAV — the nearest —, integer
//! Nakagami m). Given the drop Φ, the serving power is S = d^{−α}‖h‖², ‖h‖² ~ Gamma(m, Ω/m),
//! so P(S > θI | Φ) = E[Q(m, κI) | Φ], κ = mθd^α/Ω, and for integer m
//! Q(m, κI) = Σ_{n<m} e^{−κI}(κI)^n/n!. The b-th power is a product over b independent
//! fading copies I_1, …, I_b of the interference given Φ:
//! P_s^b = Σ_{n ∈ {0..m−1}^b} E[Π_l e^{−κI_l}(κI_l)^{n_l}/n_l! | Φ]
//!       = Σ_n [τ^n] E[exp(−Σ_l κ(1 − τ_l) I_l) | Φ].
//! Averaged over the interferers (a PPP beyond the serving UAV, independent of it given u_1),
//! E[exp(−Σ_l s_l I_l)] = exp(−Ψ_b(s)), Ψ_b(s) = ∫ [1 − Π_l (1 + s_l p)^{−m}] Λ(dp), and at
//! s_l = κ(1 − τ_l), with x = κp/(1 + κp), Π_l (1 + κ(1 − τ_l)p)^{−m} =
//! (1 + κp)^{−mb}·Π_l (1 − τ_l x)^{−m}: the exponent's Taylor coefficients are
//! a_n = W_{|n|}·Π_l c_{n_l}, c_i = (m)_i/i!, W_j = ∫ (1 + κp)^{−mb} x^j Λ(dp)
//! (`toolkit::psi::CopySums`), and
//! M_b = E_{u_1, h}[ e^{−Ψ_{mb}(κ)} · Σ_{n ∈ box} [τ^n] exp(Σ_{n≠0} a_n τ^n) ]
//! (the box sum of `taylor.rs`: every term non-negative, no cancellation). At b = 1 this is
//! the exact route's closed k = 1 form (Σ_{j<m} (−κ)^j/j!·L^{(j)}(κ)).
//!
//! **Rayleigh (m = 1)**: P_s = Π_j (1 + κp_j)^{−1}, so P_s^b = Π_j (1 + κp_j)^{−b} for any
//! real or complex b and, by the PGFL, M_b = E_{u_1,h}[exp(−Ψ_b(κ))] with the table's kernel
//! at exponent b: the imaginary moments M_{it} of the Gil–Pelaez inversion and the mean local
//! delay M_{−1} (conditional on a served drop; divergent when the integral over u_1 is).
//!
//! Expectation over u_1 ~ Gamma(1) on [0, λπR²] (beyond: no UAV, P_s = 0) and the serving
//! height by the exact route's rules (`Network::expect_over_uk_vec`; for b < 0, whose
//! integrand grows with u_1, adaptive Gauss–Kronrod to the end of the support). Accuracy:
//! that of the exact closed k = 1 form, ~1e-8 (the u_1 rule and the table), checked against
//! Haenggi's closed form and against the exact route's coverage (b = 1).

use num_complex::Complex64;

use super::taylor::{MAX_TAYLOR_WORK, box_sum, box_work};
use crate::evaluator::check_thresholds;
use crate::network::Network;
use crate::toolkit::psi::InterferenceTable;
use crate::{Error, Result};

/// The largest moment order b of the analysis (and of the simulation's estimates): the
/// moments a user asks for are b = 1…4 and −1; b ≤ 8 bounds the closed form's work.
pub const MAX_MOMENT_ORDER: i32 = 8;

/// The moment orders the engine and the analysis report by default: the mean (b = 1), the
/// second to fourth moments and the mean local delay (b = −1).
pub const DEFAULT_MOMENT_ORDERS: [i32; 5] = [1, 2, 3, 4, -1];

/// How the analysis evaluates a network's moments.
#[derive(Clone, Debug)]
enum Route {
    /// The closed k = 1 form (integer m): every b in 1..=[`MAX_MOMENT_ORDER`] whose box work
    /// fits; with m = 1 also any real b and imaginary b.
    ClosedK1 { m: u32 },
    /// Only b = 1: the exact analysis' coverage; `reason` says why no higher moment.
    CoverageOnly {
        evaluator: Box<crate::Evaluator>,
        reason: String,
    },
}

/// The analytic meta-distribution moments of a network: prepared once, every capability
/// decided in [`MetaAnalysis::new`].
///
/// ```
/// use uavcomp_stochgeo::{HeightLaw, Network, meta::MetaAnalysis};
/// // The nearest UAV (k = 1), Nakagami m = 2.
/// let net = Network::builder().k(1).build().unwrap();
/// let meta = MetaAnalysis::new(&net).unwrap();
/// let m = meta.moments(&[1.0], &[1, 2]).unwrap();
/// let (m1, m2) = (m[0][0], m[1][0]);
/// assert!(m2 < m1 && m1 * m1 <= m2); // Jensen: M_2 ≥ M_1²
/// // k = 4: the b copies share the inner serving UAVs: only M_1 (the coverage).
/// let net4 = Network::builder().build().unwrap();
/// assert!(MetaAnalysis::new(&net4).unwrap().moments(&[1.0], &[2]).is_err());
/// ```
#[derive(Clone, Debug)]
pub struct MetaAnalysis {
    net: Network,
    route: Route,
}

/// The error for a moment the route cannot give.
fn unsupported(reason: String) -> Error {
    Error::Unsupported {
        route: "meta-distribution moments",
        reason,
    }
}

/// Checks a moment order: b ∈ {−1} ∪ [1, [`MAX_MOMENT_ORDER`]].
///
/// # Errors
/// [`Error::InvalidParameter`] naming b and the valid set.
pub fn check_order(b: i32) -> Result<()> {
    if b == -1 || (1..=MAX_MOMENT_ORDER).contains(&b) {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "meta-distribution moment order b",
            value: f64::from(b),
            valid: "-1 (the mean local delay) or an integer in 1..=8",
        })
    }
}

impl MetaAnalysis {
    /// Prepares the moments of `net`.
    ///
    /// The closed k = 1 form applies to the paper's channel with k = 1 and an integer m (any
    /// b ≥ 1 whose work fits, and with m = 1 every real and imaginary b). Elsewhere only
    /// M_1 — the exact analysis' coverage — is available: for k > 1 the b fading copies of a
    /// drop share the k − 1 inner serving UAVs' positions, so E[P_s^b] does not factor
    /// through the law of T given u_k, and the b-variate law of the interference copies would
    /// need a b-dimensional inversion (not implemented); for a non-integer m the k = 1 form
    /// E[Q(m, κI)] has no finite sum; other channels are analysed for the coverage only.
    ///
    /// # Errors
    /// The exact analysis' refusal when even M_1 cannot be given.
    pub fn new(net: &Network) -> Result<Self> {
        let m = net.fading().m;
        let closed = net.channel().is_paper() && net.k() == 1 && m.fract() == 0.0;
        let route = if closed {
            Route::ClosedK1 { m: m as u32 }
        } else {
            let reason = if !net.channel().is_paper() {
                "a channel other than the paper's (LoS/NLoS, noise, antennas, association): only M_1, the exact analysis' coverage".to_string()
            } else if net.k() > 1 {
                format!(
                    "k = {} > 1: the b fading copies of a drop share the k - 1 inner serving UAVs' positions, so E[P_s^b] needs the b-variate law of the interference copies (a b-dimensional inversion, not implemented); only M_1, the exact analysis' coverage",
                    net.k()
                )
            } else {
                format!(
                    "Nakagami m = {m} is not an integer: P_s = E[Q(m, κI) | Φ] has no finite form; only M_1, the exact analysis' coverage"
                )
            };
            Route::CoverageOnly {
                evaluator: Box::new(net.evaluator(crate::Analysis::Exact)?),
                reason,
            }
        };
        Ok(Self {
            net: net.clone(),
            route,
        })
    }

    /// The network analysed.
    pub fn network(&self) -> &Network {
        &self.net
    }

    /// Whether the moment of order b is available, and if not, why.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an order outside {−1} ∪ [1, 8];
    /// [`Error::Unsupported`] naming why this network's route cannot give it.
    pub fn supports(&self, b: i32) -> Result<()> {
        check_order(b)?;
        match &self.route {
            Route::CoverageOnly { reason, .. } if b != 1 => {
                Err(unsupported(format!("M_{b}: {reason}")))
            }
            Route::CoverageOnly { .. } => Ok(()),
            Route::ClosedK1 { m } if b < 0 && *m != 1 => Err(unsupported(format!(
                "M_{b} for Nakagami m = {m}: negative moments need the product form of a Rayleigh link (m = 1); P_s = Σ_(n<m) … is a sum for m > 1"
            ))),
            Route::ClosedK1 { m } => {
                let (mm, bb) = (*m as usize, b.unsigned_abs() as usize);
                if b > 0 && box_work(mm, bb) > MAX_TAYLOR_WORK {
                    return Err(unsupported(format!(
                        "M_{b} at m = {m}: the closed form's Taylor recursion has {} products per node, above its budget {MAX_TAYLOR_WORK}",
                        box_work(mm, bb)
                    )));
                }
                Ok(())
            }
        }
    }

    /// The moments M_b(θ) (dimensionless) at each linear threshold θ ∈ [1e-5, 1e6], for each
    /// order of `orders`: `out[i][j]` is M_{orders[i]}(thresholds[j]). M_b for b ≥ 1 counts a
    /// drop without a serving UAV as P_s = 0; M_{−1} is over served drops (the mean local
    /// delay of a user who has a serving UAV).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a threshold or an order outside its range;
    /// [`Error::Unsupported`] for an order the route cannot give ([`Self::supports`]);
    /// [`Error::Divergent`] for M_{−1} where it is infinite; quadrature and table errors.
    pub fn moments(&self, thresholds: &[f64], orders: &[i32]) -> Result<Vec<Vec<f64>>> {
        check_thresholds(thresholds)?;
        for &b in orders {
            self.supports(b)?;
        }
        match &self.route {
            Route::CoverageOnly { evaluator, .. } => {
                let c = evaluator.coverage(thresholds)?;
                Ok(orders.iter().map(|_| c.clone()).collect())
            }
            Route::ClosedK1 { m } => {
                let positive: Vec<i32> = orders.iter().copied().filter(|&b| b > 0).collect();
                let pos = if positive.is_empty() {
                    Vec::new()
                } else {
                    self.closed_k1(*m, thresholds, &positive)?
                };
                let mut out = Vec::with_capacity(orders.len());
                let mut next = pos.into_iter();
                for &b in orders {
                    let v = if b > 0 {
                        next.next()
                    } else {
                        Some(self.rayleigh_real(thresholds, f64::from(b))?)
                    };
                    out.push(v.ok_or_else(|| unsupported(format!("M_{b}: no value computed")))?);
                }
                Ok(out)
            }
        }
    }

    /// E[P_s^b] of a Rayleigh network (m = 1, k = 1) for any real b ≠ 0 (b < 0: over served
    /// drops), at each threshold.
    ///
    /// # Errors
    /// [`Error::Unsupported`] unless the route is the closed k = 1 form with m = 1; as
    /// [`Self::moments`].
    pub fn real_moment(&self, thresholds: &[f64], b: f64) -> Result<Vec<f64>> {
        check_thresholds(thresholds)?;
        self.require_rayleigh("real moments")?;
        if !(b.is_finite() && b != 0.0 && b.abs() <= f64::from(MAX_MOMENT_ORDER)) {
            return Err(Error::InvalidParameter {
                name: "meta-distribution moment order b",
                value: b,
                valid: "finite, non-zero, |b| <= 8",
            });
        }
        self.rayleigh_real(thresholds, b)
    }

    /// The imaginary moments M_{it} = E[P_s^{it} | served] (complex) of a Rayleigh network at
    /// threshold θ, for each t of `ts`: the characteristic function of ln P_s, which the
    /// Gil–Pelaez inversion of the meta distribution uses.
    ///
    /// # Errors
    /// [`Error::Unsupported`] unless the route is the closed k = 1 form with m = 1; a
    /// threshold outside its range; quadrature and table errors.
    pub fn imaginary_moments(&self, threshold: f64, ts: &[f64]) -> Result<Vec<Complex64>> {
        check_thresholds(&[threshold])?;
        self.require_rayleigh("imaginary moments")?;
        let n = ts.len();
        let nodes = self.net.heights().nodes();
        let g = |u: f64| -> Result<Vec<f64>> {
            let (kap, table) = self.kappas_and_table(u, &[threshold], &nodes)?;
            let mut out = vec![0.0; 2 * n];
            for (&(_, w), kr) in nodes.iter().zip(&kap) {
                for (i, &t) in ts.iter().enumerate() {
                    let z = (-table.copy_psi_complex(kr[0], Complex64::new(0.0, t))).exp();
                    out[2 * i] += w * z.re;
                    out[2 * i + 1] += w * z.im;
                }
            }
            Ok(out)
        };
        let v = self
            .net
            .expect_over_uk_vec("imaginary moments of P_s (k = 1)", 2 * n, g)?;
        let served = self.served_probability();
        Ok((0..n)
            .map(|i| Complex64::new(v[2 * i], v[2 * i + 1]) / served)
            .collect())
    }

    /// P(the drop holds a serving UAV) = 1 − e^{−λπR²} (1 on the plane).
    pub(crate) fn served_probability(&self) -> f64 {
        1.0 - self.net.at_most_probability(self.net.k() - 1)
    }

    fn require_rayleigh(&self, what: &str) -> Result<()> {
        match self.route {
            Route::ClosedK1 { m: 1 } => Ok(()),
            _ => Err(unsupported(format!(
                "{what} need the product form P_s = Π_j (1 + κ p_j)^-1 of a Rayleigh link: the paper's channel with k = 1 and m = 1 (here k = {}, m = {})",
                self.net.k(),
                self.net.fading().m
            ))),
        }
    }

    /// Per serving-height node the κ = mθd^α/Ω of every threshold (1/W), and the
    /// interference table beyond r_1 = √(u/λπ) built for the largest κ.
    fn kappas_and_table(
        &self,
        u: f64,
        thresholds: &[f64],
        nodes: &[(f64, f64)],
    ) -> Result<(Vec<Vec<f64>>, InterferenceTable)> {
        let f = self.net.fading();
        let (lp, a) = (self.net.lambda_pi(), self.net.alpha());
        let kap: Vec<Vec<f64>> = nodes
            .iter()
            .map(|&(h, _)| {
                let da = ((u + lp * h * h) / lp).powf(a / 2.0);
                thresholds.iter().map(|&t| f.m * t * da / f.omega).collect()
            })
            .collect();
        let s_max = kap.iter().flatten().copied().fold(0.0, f64::max);
        let table = InterferenceTable::new(&self.net, u, s_max)?;
        Ok((kap, table))
    }

    /// The closed k = 1 form for the orders `orders` (all ≥ 1): `out[i][j]` = M_{orders[i]}
    /// at thresholds[j].
    fn closed_k1(&self, m: u32, thresholds: &[f64], orders: &[i32]) -> Result<Vec<Vec<f64>>> {
        let mm = m as usize;
        let (nt, nb) = (thresholds.len(), orders.len());
        let bmax = orders.iter().copied().max().unwrap_or(1) as usize;
        let jmax = bmax * (mm - 1);
        // c_i = (m)_i / i!.
        let mut c = vec![1.0; mm];
        for i in 1..mm {
            c[i] = c[i - 1] * (f64::from(m) + (i - 1) as f64) / i as f64;
        }
        let exps: Vec<f64> = orders
            .iter()
            .map(|&b| f64::from(m) * f64::from(b))
            .collect();
        let nodes = self.net.heights().nodes();
        let g = |u: f64| -> Result<Vec<f64>> {
            let (kap, table) = self.kappas_and_table(u, thresholds, &nodes)?;
            let mut out = vec![0.0; nb * nt];
            for (&(_, w), kr) in nodes.iter().zip(&kap) {
                for (j, &kappa) in kr.iter().enumerate() {
                    let sums = table.copy_sums(kappa, &exps, jmax);
                    for (i, (s, &b)) in sums.iter().zip(orders).enumerate() {
                        let boxed = if mm == 1 {
                            1.0
                        } else {
                            box_sum(mm, b as usize, &c, &s.w)
                        };
                        out[i * nt + j] += w * (-s.psi).exp() * boxed;
                    }
                }
            }
            Ok(out)
        };
        let v = self
            .net
            .expect_over_uk_vec("meta-distribution moments (k = 1)", nb * nt, g)?;
        let mut out = vec![vec![0.0; nt]; nb];
        for i in 0..nb {
            for j in 0..nt {
                let x = v[i * nt + j];
                if !(x.is_finite() && (-1e-12..=1.0 + 1e-9).contains(&x)) {
                    return Err(Error::Quadrature {
                        what: "meta-distribution moment (k = 1): not a probability",
                        value: x,
                        error: f64::NAN,
                    });
                }
                out[i][j] = x.clamp(0.0, 1.0);
            }
        }
        Ok(out)
    }

    /// E[P_s^b] for a Rayleigh network, any real b: b > 0 by the exact route's u_1 rule
    /// (the integrand is ≤ 1), b < 0 (over served drops) by adaptive quadrature, with a
    /// divergence check.
    fn rayleigh_real(&self, thresholds: &[f64], b: f64) -> Result<Vec<f64>> {
        let nodes = self.net.heights().nodes();
        let value = |u: f64, j: usize| -> Result<f64> {
            let (kap, table) = self.kappas_and_table(u, &thresholds[j..=j], &nodes)?;
            let mut acc = 0.0;
            for (&(_, w), kr) in nodes.iter().zip(&kap) {
                acc += w * (-table.copy_sums(kr[0], &[b], 0)[0].psi).exp();
            }
            Ok(acc)
        };
        if b > 0.0 {
            let g = |u: f64| -> Result<Vec<f64>> {
                (0..thresholds.len()).map(|j| value(u, j)).collect()
            };
            return self.net.expect_over_uk_vec(
                "meta-distribution moment (Rayleigh)",
                thresholds.len(),
                g,
            );
        }
        let served = self.served_probability();
        let upper = self.net.mean_count();
        // ln E_h[P_s^b | u] by log-sum-exp over the height nodes (it may exceed the double
        // range where the moment diverges).
        let ln_value = |u: f64, j: usize| -> Result<f64> {
            let (kap, table) = self.kappas_and_table(u, &thresholds[j..=j], &nodes)?;
            let terms: Vec<f64> = nodes
                .iter()
                .zip(&kap)
                .filter(|((_, w), _)| *w > 0.0)
                .map(|(&(_, w), kr)| w.ln() - table.copy_sums(kr[0], &[b], 0)[0].psi)
                .collect();
            let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            Ok(top + terms.iter().map(|t| (t - top).exp()).sum::<f64>().ln())
        };
        (0..thresholds.len())
            .map(|j| {
                // The integrand e^{−u}·E_h[P_s^b | u] behaves like e^{−u(1 − c)} for large u
                // (c = δθ/(1 − δ) at zero heights on the plane, Haenggi's condition): the
                // moment is finite iff its growth rate c stays below 1 far out (on a disk: at
                // half its u-range — at the edge itself no interferer is left —, where a
                // rate ≥ 1 means the value is set by the disk's edge, not by the network).
                let far = if upper.is_finite() {
                    (0.5 * upper).min(400.0)
                } else {
                    400.0
                };
                let rate = (ln_value(far, j)? - ln_value(far / 2.0, j)?) / (far / 2.0);
                if !(rate.is_finite() && rate < 1.0 - 1e-3) {
                    return Err(Error::Divergent {
                        quantity: "mean local delay M_-1 (the meta distribution's negative moment)",
                        reason: format!(
                            "at θ = {}: E[P_s^{b} | u_1] grows like e^(c·u_1) with c = {} >= 1 towards u_1 = {far:.0}{}",
                            thresholds[j],
                            crate::Value(rate),
                            if upper.is_finite() {
                                " on the disk: the moment is infinite on the plane and set by the disk's edge here"
                            } else {
                                ": the moment is infinite"
                            }
                        ),
                    });
                }
                let v = self.net.expect_over_uk_adaptive(
                    "meta-distribution negative moment (Rayleigh)",
                    |u| value(u, j),
                )?;
                Ok(v / served)
            })
            .collect()
    }
}
