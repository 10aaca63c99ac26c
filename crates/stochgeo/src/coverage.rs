//! Theorem 3 (`Thm: typical`): coverage probability (`Eq: CP`) and ergodic rate (`Eq: ADR`,
//! `Eq: ADR1`) from Gamma laws of T and I, plus the conditional-Gamma and exact routes.

use crate::lemmas::{GammaParams, InterferenceFit, SignalFit};
use crate::network::Network;
use crate::numerics::{
    LogGammaRule, MAX_LOG_RULE_NODES, gamma_p, gamma_q, ln_gamma, log_gamma_step,
    try_integrate_real_line,
};
use crate::toolkit::psi::InterferenceTable;
use crate::{Error, Result, Value};
use serde::{Deserialize, Serialize};

/// Theorem 3 evaluated for Gamma laws T ~ Γ(ν, θ) and I ~ Γ(ν′, θ′) (independent).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Theorem3 {
    /// (ν, θ) of the signal amplitude T.
    pub signal: GammaParams,
    /// (ν′, θ′) of the interference I.
    pub interference: GammaParams,
}

fn log_gamma_pdf(p: &GammaParams, x: f64) -> f64 {
    (p.shape - 1.0) * x.ln() - x / p.scale - p.shape * p.scale.ln() - ln_gamma(p.shape)
}

/// A named evaluation budget shared by the steps of one computation: each step charges the
/// work it is about to do (rule nodes, tensor terms, integrand calls) and the computation stops
/// with [`Error::Budget`] once the total would pass the limit.
#[derive(Debug)]
pub(crate) struct Work {
    what: &'static str,
    spent: std::cell::Cell<usize>,
    budget: usize,
}

impl Work {
    pub(crate) fn new(what: &'static str, budget: usize) -> Self {
        Self {
            what,
            spent: std::cell::Cell::new(0),
            budget,
        }
    }

    /// No budget beyond the steps' own (a single Theorem 3 evaluation is bounded by its
    /// rules' node budgets).
    pub(crate) fn unbounded() -> Self {
        Self::new("unbounded", usize::MAX)
    }

    /// Charges `n` units.
    ///
    /// # Errors
    /// [`Error::Budget`] when the total passes the budget.
    pub(crate) fn charge(&self, n: usize) -> Result<()> {
        let total = self.spent.get().saturating_add(n);
        self.spent.set(total);
        if total > self.budget {
            Err(Error::Budget {
                what: self.what,
                budget: self.budget,
            })
        } else {
            Ok(())
        }
    }
}

/// The evaluation budget of one conditional-Gamma call (coverage at all thresholds, the rate,
/// or densities at all points): 2·10⁸ units, a unit being one incomplete-gamma evaluation of
/// `Eq: CP`, one ln(1 + e^z) term of `Eq: ADR` or one integrand call of `Eq: SIR1-apdf`.
/// Typical calls use 10⁴–10⁵ (≈ 60 values of u_k, each ≈ 40 nodes per threshold or ≈ 2 000
/// rate terms); the rate at α = 4, λ = 4 /km², k = 1 (3 km disk) needs more than 2·10⁷ and
/// takes 0.5 s (release build, idle machine: the rate's units cost ≲ 0.025 µs). Budgets of
/// 2·10⁶ and 2·10⁷ refused ordinary points of the 60-point study
/// `docs/studies/alpha-lambda-k.toml` (found by the Slurm test); 2·10⁸ answers all of them and
/// still stops a runaway call after seconds, not minutes.
pub const CONDITIONAL_WORK_BUDGET: usize = 200_000_000;

impl Theorem3 {
    /// Coverage probability P(SIR > γ) for a linear threshold γ, `Eq: CP`:
    /// E[Q(ν, √(γθ′Y)/θ)] with Y = I/θ′ ~ Γ(ν′, 1).
    ///
    /// Method: the [`LogGammaRule`] trapezoid in ln y (≈ 20–40 incomplete-gamma evaluations,
    /// a few µs, for shapes ≥ 0.5), its step also capped by the aliasing bound of the cut-off
    /// of Q(ν, ·) (a Gamma(ν) density in ln y / 2) so that the cut-off is resolved. Below
    /// ν′ = [`SMALL_INTERFERENCE_SHAPE`] (when ν > ν′) the rule over Y would need ∝ 1/ν′ nodes
    /// (its left tail is long: the conditional interference of a CoMP set reaching the disk's
    /// edge has ν′ → 0), so the same probability is taken over the signal instead,
    /// P(θ²X² > γθ′Y) = E[P(ν′, θ²X²/(γθ′))] with X = T/θ ~ Γ(ν, 1), by the rule of Gamma(ν)
    /// with its step capped by the cut-off of P(ν′, ·) (a Gamma(ν′) density in 2 ln x).
    /// Accuracy ~1e-12 absolute, tested against the adaptive
    /// [`crate::reference::coverage_adaptive`] for shapes 0.001…40 (both forms against each
    /// other where both apply). γ ≤ 0 gives 1.
    ///
    /// # Errors
    /// [`Error::Unsupported`] when both shapes are below [`MIN_RULE_SHAPE`];
    /// [`Error::Quadrature`] when the rule still exceeds its node budget or a value is not
    /// finite.
    pub fn coverage(&self, gamma_th: f64) -> Result<f64> {
        self.coverage_charged(gamma_th, &Work::unbounded())
    }

    /// [`Self::coverage`], charging the rule's nodes to `work`.
    pub(crate) fn coverage_charged(&self, gamma_th: f64, work: &Work) -> Result<f64> {
        self.check_rule_shapes()?;
        if self.interference.shape < SMALL_INTERFERENCE_SHAPE
            && self.signal.shape > self.interference.shape
        {
            self.coverage_over_signal(gamma_th, work)
        } else {
            self.coverage_over_interference(gamma_th, work)
        }
    }

    /// Checks that one of the two shapes is at least [`MIN_RULE_SHAPE`], so that
    /// [`Self::coverage`] has a log rule within its node budget.
    ///
    /// # Errors
    /// [`Error::Unsupported`] naming both shapes.
    pub fn check_rule_shapes(&self) -> Result<()> {
        let (nu, nu_i) = (self.signal.shape, self.interference.shape);
        if nu.max(nu_i) < MIN_RULE_SHAPE {
            return Err(Error::Unsupported {
                route: "Eq: CP (Theorem 3 for Gamma laws)",
                reason: format!(
                    "both Gamma shapes, ν = {} (signal) and ν′ = {} (interference), are below {MIN_RULE_SHAPE}: the moment-matched laws are degenerate (nearly all mass at 0, a heavy tail) and the log rules would need more than {MAX_LOG_RULE_NODES} nodes",
                    Value(nu),
                    Value(nu_i)
                ),
            });
        }
        Ok(())
    }

    /// `Eq: CP` as E_Y[Q(ν, √(γθ′Y)/θ)] (see [`Self::coverage`]).
    pub(crate) fn coverage_over_interference(&self, gamma_th: f64, work: &Work) -> Result<f64> {
        if gamma_th <= 0.0 {
            return Ok(1.0);
        }
        let (s, i) = (self.signal, self.interference);
        let c = (gamma_th * i.scale).sqrt() / s.scale;
        // The cut-off of Q(ν, c√y) in s = ln y is a Gamma(ν) density in s/2: its aliasing
        // error at step h is that of the Gamma(ν) rule at step h/2.
        let h_q = 2.0 * log_gamma_step(s.shape, 0.5, 1e-13);
        let rule = LogGammaRule::new(i.shape, h_q.min(0.5), 1e-13);
        work.charge(rule.nodes.len())?;
        let p = rule.mean_of("Eq: CP", |y| Ok(gamma_q(s.shape, c * y.sqrt())))?;
        Ok(p.clamp(0.0, 1.0))
    }

    /// `Eq: CP` as E_X[P(ν′, θ²X²/(γθ′))], X ~ Γ(ν, 1) (see [`Self::coverage`]).
    pub(crate) fn coverage_over_signal(&self, gamma_th: f64, work: &Work) -> Result<f64> {
        if gamma_th <= 0.0 {
            return Ok(1.0);
        }
        let (s, i) = (self.signal, self.interference);
        let d = s.scale * s.scale / (gamma_th * i.scale);
        // The cut-off of P(ν′, d·x²) in s = ln x is a Gamma(ν′) density in 2s: its aliasing
        // error at step h is that of the Gamma(ν′) rule at step 2h.
        let h_p = 0.5 * log_gamma_step(i.shape, 1.0, 1e-13);
        let rule = LogGammaRule::new(s.shape, h_p.min(0.5), 1e-13);
        work.charge(rule.nodes.len())?;
        let p = rule.mean_of("Eq: CP (over the signal)", |x| {
            Ok(gamma_p(i.shape, d * x * x))
        })?;
        Ok(p.clamp(0.0, 1.0))
    }

    /// Density of the SIR at z, `Eq: SIR1-apdf`: ∫ x·f_S(zx)·f_I(x) dx with f_S the density
    /// of S = T² (`Eq: S-ccdf`).
    ///
    /// # Errors
    /// [`Error::Quadrature`].
    pub fn sir_pdf(&self, z: f64) -> Result<f64> {
        self.sir_pdf_charged(z, &Work::unbounded())
    }

    /// [`Self::sir_pdf`], charging every integrand call to `work` (the adaptive rule's own
    /// budget is [`crate::numerics::MAX_QUADRATURE_EVALS`] calls).
    pub(crate) fn sir_pdf_charged(&self, z: f64, work: &Work) -> Result<f64> {
        if z <= 0.0 {
            return Ok(0.0);
        }
        let (s, i) = (self.signal, self.interference);
        // f_S(v) = f_T(√v)/(2√v); x = θ′e^t (the log variable keeps the integrand regular
        // at x = 0 for small shapes).
        let f = |t: f64| {
            work.charge(1)?;
            let x = i.scale * t.exp();
            // The integrand's limits at x → 0 and x → ∞ are 0 (both Gamma densities decay
            // there): points beyond the double range are those limits, not failures.
            let tt = (z * x).sqrt();
            if x == 0.0 || x.is_infinite() || tt == 0.0 || tt.is_infinite() {
                return Ok(0.0);
            }
            Ok(
                (log_gamma_pdf(&i, x) + log_gamma_pdf(&s, tt) + 2.0 * x.ln() - (2.0 * tt).ln())
                    .exp(),
            )
        };
        // Peak of the I density in t; width 1/√ν′ (the S factor can only narrow it).
        let center = i.shape.ln();
        try_integrate_real_line("Eq: SIR1-apdf", f, center, 1.0 / i.shape.sqrt(), 1e-11, 0.0)
    }

    /// Density of S = T² at v (`Eq: S-ccdf`).
    pub fn signal_power_pdf(&self, v: f64) -> f64 {
        if v <= 0.0 {
            return 0.0;
        }
        let t = v.sqrt();
        (log_gamma_pdf(&self.signal, t) - (2.0 * t).ln()).exp()
    }

    /// A typical SIR scale E[T²]/E[I] used to place the quadrature (the reference routes').
    #[cfg(test)]
    pub(crate) fn sir_scale(&self) -> f64 {
        let (s, i) = (self.signal, self.interference);
        (s.shape * (s.shape + 1.0) * s.scale * s.scale / i.mean()).max(1e-6)
    }

    /// ∫₀^∞ g(z) dz for a function concentrated around `scale`, via z = scale·e^t (adaptive,
    /// rtol 1e-10; the first error of g is returned, a non-finite value is an error).
    #[cfg(test)]
    pub(crate) fn integrate_log(
        what: &'static str,
        g: impl Fn(f64) -> Result<f64>,
        scale: f64,
    ) -> Result<f64> {
        let h = |t: f64| {
            let z = scale * t.exp();
            if z == 0.0 || z.is_infinite() {
                return Ok(0.0);
            }
            let v = g(z)?;
            Ok(if v == 0.0 { 0.0 } else { v * z })
        };
        crate::numerics::try_integrate_real_line(what, h, 0.0, 2.0, 1e-10, 1e-14)
    }

    /// The factor 2Γ(ν + 2ν′) by which the printed `Eq: ADR1` falls short (see
    /// [`crate::reference::ergodic_rate_pcf`]).
    pub fn adr1_missing_factor(&self) -> f64 {
        2.0 * (ln_gamma(self.signal.shape + 2.0 * self.interference.shape)).exp()
    }

    /// Ergodic rate E[ln(1 + SIR)] (nats) = E[ln(1 + θ²X²/(θ′Y))], X ~ Γ(ν, 1), Y ~ Γ(ν′, 1)
    /// independent — the value of `Eq: ADR`.
    ///
    /// Method: the tensor product of two [`LogGammaRule`]s (trapezoid in ln x and ln y, steps
    /// ≤ 0.25 and ≤ 0.4), with ln(1 + e^z) evaluated stably; the integrand is analytic in a
    /// strip of half-width π/2 in ln x (π in ln y), so the strip's error is ≈ e^{−π²/0.25}
    /// (tested to 1.3e-9 against `Eq: ADR` by nested adaptive quadrature, the coverage
    /// integral and `Eq: ADR1` in [`crate::reference`]). ≈ 1 000–2 000 terms, ≈ 15 µs at
    /// shapes ≥ 0.5; the node count grows like 1/shape below, bounded by [`MAX_RATE_TERMS`].
    ///
    /// # Errors
    /// [`Error::Quadrature`] when a rule is incomplete or the tensor product would exceed
    /// [`MAX_RATE_TERMS`] (shapes ≲ 0.02).
    pub fn ergodic_rate(&self) -> Result<f64> {
        self.ergodic_rate_charged(&Work::unbounded())
    }

    /// [`Self::ergodic_rate`], charging the tensor product's terms to `work`.
    pub(crate) fn ergodic_rate_charged(&self, work: &Work) -> Result<f64> {
        let (s, i) = (self.signal, self.interference);
        // ln(1 + e^z) has its poles at Im z = ±π, i.e. Im(ln x) = ±π/2 and Im(ln y) = ±π.
        let rx = LogGammaRule::new(s.shape, 0.25, 1e-13);
        let ry = LogGammaRule::new(i.shape, 0.4, 1e-13);
        let terms = rx.nodes.len() * ry.nodes.len();
        if !rx.is_complete() || !ry.is_complete() || terms > MAX_RATE_TERMS {
            return Err(Error::Quadrature {
                what: "Eq: ADR (tensor log rule over the budget)",
                value: terms as f64,
                error: f64::NAN,
            });
        }
        work.charge(terms)?;
        let shift = (s.scale * s.scale / i.scale).ln();
        let ly: Vec<(f64, f64)> = ry.nodes.iter().map(|&(y, w)| (y.ln(), w)).collect();
        let mut total = 0.0;
        for &(x, wx) in &rx.nodes {
            let a = 2.0 * x.ln() + shift;
            let inner: f64 = ly.iter().map(|&(lny, wy)| wy * softplus(a - lny)).sum();
            total += wx * inner;
        }
        if total.is_finite() {
            Ok(total)
        } else {
            Err(Error::Quadrature {
                what: "Eq: ADR",
                value: total,
                error: f64::NAN,
            })
        }
    }
}

/// Below this interference shape ν′ [`Theorem3::coverage`] integrates over the signal law
/// instead of the interference law: the log rule of Gamma(ν′) needs ≈ ln(1e13)/(ν′h) nodes
/// on its left tail (≈ 120 at ν′ = 0.5, h = 0.5, and 20 000 — the budget — at ν′ ≈ 0.003).
pub const SMALL_INTERFERENCE_SHAPE: f64 = 0.5;

/// The smallest Gamma shape whose [`LogGammaRule`] (step ≤ 0.5, tolerance 1e-13) fits the
/// node budget [`MAX_LOG_RULE_NODES`]: its left tail needs ≈ ln(1e15)/(ν·h) ≈ 14 000 nodes at
/// ν = 0.005. [`Theorem3::coverage`] needs one of its two shapes at least this large.
pub const MIN_RULE_SHAPE: f64 = 0.005;

/// The small u_k = λπr_k² at which the conditional-Gamma route's constructor probes the
/// conditional laws (dimensionless): the log rule over Gamma(k) reaches u_k ≈ 1e-15 at k = 1,
/// and the conditional laws have converged to their u_k → 0 limit well before.
pub const CONDITIONAL_PROBE_LOW_UK: f64 = 1e-12;

/// The number of u_k values at which the conditional-Gamma constructor probes the fits (≈ 2
/// per decade of u_k; each probe is a few µs).
pub const CONDITIONAL_PROBE_POINTS: usize = 33;

/// The largest tensor product of log rules [`Theorem3::ergodic_rate`] evaluates (ln(1 + e^z)
/// terms): 4·10⁶ ≈ 40 ms, so a conditional-Gamma rate (≈ 60 of them) stays within seconds.
pub const MAX_RATE_TERMS: usize = 4_000_000;

/// ln(1 + e^z) without overflow or cancellation.
fn softplus(z: f64) -> f64 {
    if z > 0.0 {
        z + (-z).exp().ln_1p()
    } else {
        z.exp().ln_1p()
    }
}

/// Which analysis evaluates the coverage probability and rate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Analysis {
    /// Theorem 3 with Gamma laws from Lemma 1 and Lemma 2 in the chosen variants.
    Gamma {
        /// Lemma 1 variant.
        signal: SignalFit,
        /// Lemma 2 variant.
        interference: InterferenceFit,
    },
    /// Condition on r_k (then T and I are independent), fit a Gamma law to each conditional law
    /// from its exact conditional moments, apply `Eq: CP`, and average over r_k.
    ConditionalGamma,
    /// Approximation-free numerical evaluation: for k = 1 with integer m the Laplace functional
    /// of the interference beyond r_1 with exact derivatives; otherwise conditioning on r_k,
    /// the law of T by convolution and F_I by Laplace inversion (see `exact.rs`).
    Exact,
}

impl Analysis {
    /// The paper as printed: Lemma 1 and Lemma 2 literal.
    pub const PAPER: Self = Self::Gamma {
        signal: SignalFit::Literal,
        interference: InterferenceFit::Literal,
    };

    /// Every variant, the paper's first.
    pub fn all() -> Vec<Self> {
        let mut v = Vec::new();
        for signal in [
            SignalFit::Literal,
            SignalFit::Corrected,
            SignalFit::ExactMoments,
        ] {
            for interference in [
                InterferenceFit::Literal,
                InterferenceFit::Campbell,
                InterferenceFit::Excluded,
            ] {
                v.push(Self::Gamma {
                    signal,
                    interference,
                });
            }
        }
        v.push(Self::ConditionalGamma);
        v.push(Self::Exact);
        v
    }

    /// A stable name, e.g. `gamma-literal-literal`, `conditional-gamma`, `exact`.
    pub fn name(&self) -> String {
        match self {
            Self::Gamma {
                signal,
                interference,
            } => {
                let s = match signal {
                    SignalFit::Literal => "literal",
                    SignalFit::Corrected => "corrected",
                    SignalFit::ExactMoments => "exact-moments",
                };
                let i = match interference {
                    InterferenceFit::Literal => "literal",
                    InterferenceFit::Campbell => "campbell",
                    InterferenceFit::Excluded => "excluded",
                };
                format!("gamma-{s}-{i}")
            }
            Self::ConditionalGamma => "conditional-gamma".into(),
            Self::Exact => "exact".into(),
        }
    }

    /// Parses [`Self::name`]; also accepts `paper` for [`Self::PAPER`].
    pub fn parse(s: &str) -> Option<Self> {
        if s == "paper" {
            return Some(Self::PAPER);
        }
        Self::all().into_iter().find(|a| a.name() == s)
    }
}

/// A quantity whose density the analysis provides (Fig. 7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Quantity {
    /// Signal power S = T² (W, with unit transmit power).
    Signal,
    /// Interference power I (W).
    Interference,
    /// SIR (linear).
    Sir,
}

impl Theorem3 {
    /// Density of `q` at x under these Gamma laws.
    ///
    /// # Errors
    /// [`Error::Quadrature`] (SIR only).
    pub fn density(&self, q: Quantity, x: f64) -> Result<f64> {
        self.density_charged(q, x, &Work::unbounded())
    }

    /// [`Self::density`], charging the SIR integral's calls (or one unit) to `work`.
    pub(crate) fn density_charged(&self, q: Quantity, x: f64, work: &Work) -> Result<f64> {
        if x.is_infinite() {
            return Ok(0.0);
        }
        match q {
            Quantity::Signal => work.charge(1).map(|()| self.signal_power_pdf(x)),
            Quantity::Interference => work.charge(1).map(|()| self.interference.pdf(x)),
            Quantity::Sir => self.sir_pdf_charged(x, work),
        }
    }
}

impl Network {
    /// Density of S, I or the SIR at x (W⁻¹, W⁻¹, 1) by the chosen analysis: `Eq: S-ccdf`,
    /// `Eq: I-apdf`, `Eq: SIR1-apdf` for the Gamma variants; their mixture over u_k for
    /// `ConditionalGamma`. A thin wrapper over [`crate::Evaluator::density`] (which prepares
    /// the route once for many points: prefer it in loops).
    ///
    /// # Errors
    /// As [`Network::evaluator`] and [`crate::Evaluator::density`] (the exact route has no
    /// densities: [`Error::Unsupported`]).
    pub fn density(&self, analysis: Analysis, q: Quantity, x: f64) -> Result<f64> {
        Ok(self.evaluator(analysis)?.density(q, &[x])?[0])
    }

    /// The default analysis of this network ([`Network::best_evaluator`]): `Exact` (whose
    /// evaluator explains why, where it refuses).
    pub fn best_analysis(&self) -> Analysis {
        self.best_evaluator()
            .map_or(Analysis::Exact, |e| e.analysis())
    }

    /// Theorem 3's Gamma parameters for the chosen Lemma 1 and Lemma 2 variants.
    ///
    /// # Errors
    /// As [`Network::signal_gamma`] and [`Network::interference_gamma`].
    pub fn theorem3(&self, signal: SignalFit, interference: InterferenceFit) -> Result<Theorem3> {
        Ok(Theorem3 {
            signal: self.signal_gamma(signal)?,
            interference: self.interference_gamma(interference)?,
        })
    }

    /// Conditional Gamma laws of T and I given u_k = λπr_k² (exact conditional moments).
    pub(crate) fn conditional_theorem3(&self, u_k: f64) -> Result<Theorem3> {
        let lp = self.lambda_pi();
        let a = self.alpha();
        let k = self.k() as f64;
        let f = self.fading();
        let eh = f.mean_amplitude();
        // (1/U)∫₀^U (u + c)^{−s} du, in the expm1/ln1p form: the difference of powers cancels
        // catastrophically for U ≪ c (the fixed rules reach u_k ~ 1e-4).
        let avg_pow = |c: f64, s: f64| -> f64 {
            if c == 0.0 {
                return u_k.powf(-s) / (1.0 - s);
            }
            let l = (u_k / c).ln_1p();
            if (s - 1.0).abs() < 1e-12 {
                l / u_k
            } else {
                c.powf(1.0 - s) * ((1.0 - s) * l).exp_m1() / (u_k * (1.0 - s))
            }
        };
        let (mut c1_in, mut c2_in, mut c1_k, mut c2_k) = (0.0, 0.0, 0.0, 0.0);
        for (h, w) in self.heights().nodes() {
            let c = lp * h * h;
            if self.k() > 1 {
                if c == 0.0 && a / 2.0 >= 1.0 {
                    return Err(Error::Divergent {
                        quantity: "conditional signal moment",
                        reason:
                            "serving UAVs at zero height inside r_k: E[r^-α] infinite for α ≥ 2"
                                .into(),
                    });
                }
                c1_in += w * avg_pow(c, a / 4.0);
                c2_in += w * avg_pow(c, a / 2.0);
            }
            c1_k += w * (u_k + c).powf(-a / 4.0);
            c2_k += w * (u_k + c).powf(-a / 2.0);
        }
        let (s1, s2) = (lp.powf(a / 4.0), lp.powf(a / 2.0));
        let (c1_in, c2_in, c1_k, c2_k) = (c1_in * s1, c2_in * s2, c1_k * s1, c2_k * s2);
        let mean = eh * ((k - 1.0) * c1_in + c1_k);
        let var = (k - 1.0) * (f.omega * c2_in - (eh * c1_in).powi(2))
            + (f.omega * c2_k - (eh * c1_k).powi(2));
        let signal = GammaParams::from_mean_var("conditional signal", mean, var)?;
        let (mi, vi) = self.interference_mean_var_given(u_k)?;
        let interference = GammaParams::from_mean_var("conditional interference", mi, vi)?;
        Ok(Theorem3 {
            signal,
            interference,
        })
    }

    /// The conditional-Gamma coverage at each linear threshold: E over u_k of `Eq: CP` for the
    /// conditional Gamma laws ([`Self::expect_over_uk_vec`]), within
    /// [`CONDITIONAL_WORK_BUDGET`].
    ///
    /// # Errors
    /// [`Error::Budget`]; the errors of the conditional laws and of `Eq: CP`.
    pub(crate) fn conditional_gamma_coverage(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        let work = Work::new(
            "conditional-Gamma coverage (CONDITIONAL_WORK_BUDGET)",
            CONDITIONAL_WORK_BUDGET,
        );
        self.expect_over_uk_vec("conditional-Gamma coverage", thresholds.len(), |u| {
            let t = self.conditional_theorem3(u)?;
            thresholds
                .iter()
                .map(|&g| t.coverage_charged(g, &work))
                .collect()
        })
    }

    /// The conditional-Gamma ergodic rate (nats): E over u_k of `Eq: ADR` for the conditional
    /// Gamma laws, within [`CONDITIONAL_WORK_BUDGET`].
    ///
    /// # Errors
    /// [`Error::Budget`]; the errors of the conditional laws and of `Eq: ADR`.
    pub(crate) fn conditional_gamma_rate(&self) -> Result<f64> {
        let work = Work::new(
            "conditional-Gamma rate (CONDITIONAL_WORK_BUDGET)",
            CONDITIONAL_WORK_BUDGET,
        );
        self.expect_over_uk("conditional-Gamma rate", |u| {
            self.conditional_theorem3(u)?.ergodic_rate_charged(&work)
        })
    }

    /// The conditional-Gamma density of `q` at each point: the mixture over u_k of the
    /// conditional Gamma laws' densities, within [`CONDITIONAL_WORK_BUDGET`].
    ///
    /// # Errors
    /// [`Error::Budget`]; the errors of the conditional laws and of the densities.
    pub(crate) fn conditional_gamma_density(&self, q: Quantity, x: &[f64]) -> Result<Vec<f64>> {
        let work = Work::new(
            "conditional-Gamma density (CONDITIONAL_WORK_BUDGET)",
            CONDITIONAL_WORK_BUDGET,
        );
        self.expect_over_uk_vec("conditional-Gamma density", x.len(), |u| {
            let t = self.conditional_theorem3(u)?;
            x.iter().map(|&v| t.density_charged(q, v, &work)).collect()
        })
    }

    /// The conditional-Gamma route's construction check: the conditional laws are built on a
    /// geometric grid of [`CONDITIONAL_PROBE_POINTS`] values of u_k = λπr_k² from
    /// [`CONDITIONAL_PROBE_LOW_UK`] (the left end the rules over u_k visit) to the right end of
    /// the law of u_k (k + 30√k + 80, or just inside λπR² on a small disk), and each must leave
    /// `Eq: CP` a log rule within budget ([`Theorem3::check_rule_shapes`]). Why a grid: the
    /// fitted shapes move by orders of magnitude with u_k (low heights and a large α make the
    /// serving distances' d^{−α/2} heavy-tailed as r_k grows; nearby interferers do the same to
    /// I as r_k shrinks), and a degenerate fit anywhere would make the route fail mid-way.
    ///
    /// # Errors
    /// As [`Self::conditional_theorem3`]; [`Error::Unsupported`] naming the route, u_k and the
    /// degenerate shapes.
    pub(crate) fn conditional_gamma_probe(&self) -> Result<()> {
        let k = self.k() as f64;
        let hi = (k + 30.0 * k.sqrt() + 80.0).min(self.mean_count() * (1.0 - 1e-9));
        let lo = CONDITIONAL_PROBE_LOW_UK.min(0.5 * hi);
        let n = CONDITIONAL_PROBE_POINTS;
        for j in 0..n {
            let u = lo * (hi / lo).powf(j as f64 / (n - 1) as f64);
            let t = self.conditional_theorem3(u)?;
            t.check_rule_shapes().map_err(|e| match e {
                Error::Unsupported { reason, .. } => Error::Unsupported {
                    route: "conditional-gamma",
                    reason: format!(
                        "given u_k = λπr_k² = {}: {reason}; use the exact route",
                        Value(u)
                    ),
                },
                e => e,
            })?;
        }
        Ok(())
    }

    /// Reference (tests only): Ψ^{(j)}(s | u_1) by adaptive quadrature per height and order.
    #[cfg(test)]
    fn log_laplace_derivatives(&self, s: f64, u_1: f64, jmax: usize) -> Result<Vec<f64>> {
        let f = self.fading();
        let (m, om) = (f.m, f.omega);
        let a = self.alpha();
        let r0sq = u_1 / self.lambda_pi();
        let big = self.radius();
        let mut out = vec![0.0; jmax + 1];
        for (h, wt) in self.heights().nodes() {
            let w0 = r0sq + h * h;
            if w0 <= 0.0 {
                return Err(Error::Divergent {
                    quantity: "interference Laplace transform",
                    reason: "interferer at zero distance".into(),
                });
            }
            let xmax = if big.is_finite() {
                ((big * big + h * h) / w0).ln()
            } else {
                f64::INFINITY
            };
            for (j, slot) in out.iter_mut().enumerate() {
                // d^j/ds^j [1 − (1 + s p)^{−m}] = −(−1)^j (m)_j p^j (1 + s p)^{−m−j}, j ≥ 1.
                let rising: f64 = (0..j).map(|i| m + i as f64).product();
                let g = |x: f64| {
                    let w = w0 * x.exp();
                    if w.is_infinite() {
                        return 0.0;
                    }
                    let p = om * w.powf(-a / 2.0) / m;
                    let val = if j == 0 {
                        -(-m * (s * p).ln_1p()).exp_m1()
                    } else {
                        -(if j % 2 == 0 { 1.0 } else { -1.0 })
                            * rising
                            * p.powi(j as i32)
                            * (1.0 + s * p).powf(-m - j as f64)
                    };
                    val * w
                };
                let v = if xmax.is_finite() {
                    crate::numerics::integrate(
                        "interference Laplace functional",
                        g,
                        0.0,
                        xmax,
                        1e-12,
                        0.0,
                    )?
                } else {
                    crate::numerics::integrate_to_infinity(
                        "interference Laplace functional",
                        g,
                        0.0,
                        1.0 / (a / 2.0 - 1.0),
                        1e-12,
                        0.0,
                    )?
                };
                *slot += wt * std::f64::consts::PI * self.lambda() * v;
            }
        }
        Ok(out)
    }

    /// Exact coverage of the nearest-UAV link (k = 1) with integer Nakagami m at a linear
    /// threshold γ: P = E_{r_1,h}[E_I Q(m, mγ I d^α/Ω)], and for integer m
    /// E_I[Q(m, κI)] = Σ_{j<m} (−κ)^j/j!·L^{(j)}(κ) with L = e^{−Ψ} differentiated exactly
    /// (Ψ from [`InterferenceTable`]). The caller (the evaluator's constructor) guarantees
    /// k = 1 and 1 ≤ m ≤ [`crate::evaluator::MAX_CLOSED_K1_M`].
    pub(crate) fn exact_coverage_k1(&self, m: u32, gamma_th: f64) -> Result<f64> {
        let f = self.fading();
        let m = m as usize;
        let mf = m as f64;
        let lp = self.lambda_pi();
        let a = self.alpha();
        let nodes = self.heights().nodes();
        let g = |u: f64| {
            let kappas: Vec<f64> = nodes
                .iter()
                .map(|&(h, _)| mf * gamma_th * ((u + lp * h * h) / lp).powf(a / 2.0) / f.omega)
                .collect();
            let s_max = kappas.iter().copied().fold(0.0, f64::max);
            let table = InterferenceTable::new(self, u, s_max)?;
            let mut acc = 0.0;
            for (&(_, w), &kappa) in nodes.iter().zip(&kappas) {
                let psi = table.log_laplace(kappa, m - 1);
                // L^{(n)} = −Σ_{i<n} C(n−1, i) Ψ^{(i+1)} L^{(n−1−i)}.
                let mut l = vec![(-psi[0]).exp()];
                for n in 1..m {
                    let mut v = 0.0;
                    let mut c = 1.0;
                    for i in 0..n {
                        if i > 0 {
                            c *= (n - i) as f64 / i as f64;
                        }
                        v -= c * psi[i + 1] * l[n - 1 - i];
                    }
                    l.push(v);
                }
                let mut term = 0.0;
                let mut fact = 1.0;
                for (j, lj) in l.iter().enumerate() {
                    if j > 0 {
                        fact *= j as f64;
                    }
                    term += (-kappa).powi(j as i32) / fact * lj;
                }
                acc += w * term;
            }
            Ok(acc)
        };
        self.expect_over_uk("exact coverage (k = 1)", g)
            .map(|p| p.clamp(0.0, 1.0))
    }

    /// Coverage probability P(SIR > γ) at each linear threshold, by the chosen analysis: a thin
    /// wrapper over [`Network::evaluator`] and [`crate::Evaluator::coverage`].
    ///
    /// # Errors
    /// As those two.
    pub fn coverage_probability(&self, analysis: Analysis, thresholds: &[f64]) -> Result<Vec<f64>> {
        self.evaluator(analysis)?.coverage(thresholds)
    }

    /// Ergodic rate E[ln(1 + SIR)] in nats by the chosen analysis: a thin wrapper over
    /// [`Network::evaluator`] and [`crate::Evaluator::ergodic_rate`].
    ///
    /// # Errors
    /// As those two.
    pub fn ergodic_rate(&self, analysis: Analysis) -> Result<f64> {
        self.evaluator(analysis)?.ergodic_rate()
    }
}

#[cfg(test)]
mod tests;
