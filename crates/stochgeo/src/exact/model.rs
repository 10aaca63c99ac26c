//! The link model as the exact route sees it: the conditioning rule, and per conditioning
//! node the serving terms' scale mixtures (per link state, each state with its amplitude
//! law) and the interference law beyond them. Everything after this — the law of T, F_I on
//! its lattice, the sums, the ln t fallback — is the same for every channel.
//!
//! * The paper's single state with the nearest association (any noise, any number of
//!   antennas): u_k = λπr_k² ~ Gamma(k) on [`Network::exact_u_rule`], the serving scales of
//!   [`Network::signal_scales`] (the inner UAVs by the rule in w), the interference as the
//!   network's table beyond r_k ([`InterferenceTable::new`], closed-form height density).
//! * Every other link model (LoS/NLoS, the strongest association): the same u_k rule for the
//!   nearest association; for the strongest, v_k = Λ(G > g_k) ~ Gamma(k) (the path gains
//!   of a PPP with independent marks form a PPP: mapping theorem) with its nodes placed in
//!   ln g ([`Model::strongest_rule`]). The serving terms and the interferers are populations
//!   of [`Populations`] (their height average folded into one density in w), the
//!   interference one Ψ table per state ([`InterferenceLaw`]).
//!
//! A serving term in state ξ is c·A with c = √G_ξ(w) and A ~ Nakagami(N·m_ξ, N·Ω) (MRT over
//! N antennas: the serving gain is Gamma(N m_ξ, Ω/m_ξ)); an interferer's power is G_ξ(w)·g
//! with g ~ Gamma(m_ξ, Ω/m_ξ) (its beam is not steered to the user).

use super::Scales;
use super::population::{Populations, Region};
use crate::channel::Association;
use crate::network::Network;
use crate::numerics::{cached_gauss_legendre, euler_max_abs_s, ln_gamma};
use crate::toolkit::psi::{InterferenceLaw, InterferenceTable, UPPER_POINT_TAIL};
use crate::{Error, Result};

/// A serving term's amplitude law in one link state: Nakagami with shape `m` (= N·m_ξ) and
/// spread `omega` (= N·Ω, E A² = omega).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AmpLaw {
    pub(crate) m: f64,
    pub(crate) omega: f64,
}

impl AmpLaw {
    /// E[A] = Γ(m + ½)/Γ(m)·√(Ω/m) (the network's `Nakagami::mean_amplitude` for N = 1).
    pub(crate) fn mean(&self) -> f64 {
        crate::network::Nakagami {
            m: self.m,
            omega: self.omega,
        }
        .mean_amplitude()
    }
}

/// A scale mixture split by link state: `[ξ]` holds the (c, weight) pairs of state ξ.
pub(crate) type StateScales = Vec<Scales>;

/// The interference law of one conditioning node.
pub(crate) enum Interference {
    /// The paper's single state: the PPP beyond r_k = √(u_k/λπ), tabulated from the network
    /// for each range of s ([`InterferenceTable::new`]).
    Beyond { u: f64 },
    /// A link model's per-state tables (valid for every s), with E[I] (W), Var I (W²) and
    /// the void probability P(I = 0).
    States {
        law: InterferenceLaw,
        moments: (f64, f64),
        void: f64,
    },
}

/// What the exact route computes with at one conditioning node.
pub(crate) struct Conditional {
    /// The k-th serving term's mixture per state.
    pub(crate) kth: StateScales,
    /// One inner serving term's mixture per state (every state empty at k = 1).
    pub(crate) inner: StateScales,
    pub(crate) interference: Interference,
}

impl Conditional {
    /// Whether there are inner terms (k > 1).
    pub(crate) fn has_inner(&self) -> bool {
        self.inner.iter().any(|s| !s.is_empty())
    }
}

/// How the model builds its conditionals.
enum Kind {
    /// The paper's single state, nearest association.
    Paper,
    /// Any other link model.
    Channel(Box<Populations>),
}

/// The link model of a network for the exact route (see the module documentation).
pub(crate) struct Model<'a> {
    pub(crate) net: &'a Network,
    /// The serving terms' amplitude law per state.
    pub(crate) laws: Vec<AmpLaw>,
    /// The normalised noise σ²/(P_t G₁) (m^{−α}, 0 for the SIR).
    pub(crate) sigma2: f64,
    kind: Kind,
}

impl<'a> Model<'a> {
    /// The model of `net`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a link model on the plane (its populations are
    /// integrated over the disk).
    pub(crate) fn new(net: &'a Network) -> Result<Self> {
        let ch = net.channel();
        let n = ch.antennas() as f64;
        let omega = net.fading().omega;
        let paper = !ch.is_state_mixture() && ch.association() == Association::NearestHorizontal;
        let kind = if paper {
            Kind::Paper
        } else {
            if !net.radius().is_finite() {
                return Err(Error::InvalidParameter {
                    name: "region for a LoS/NLoS or strongest-association channel",
                    value: f64::INFINITY,
                    valid: "a disk (the link model's populations are integrated over the disk)",
                });
            }
            // The populations are integrated in ln w from r_a² + Hmin²: at Hmin = 0 the inner
            // UAVs (k > 1) or the strongest's (any k) reach w = 0, unbounded path gains.
            let zero_h = net.heights().range().0 == 0.0;
            if zero_h && (net.k() > 1 || ch.association() == Association::StrongestAverage) {
                return Err(Error::InvalidParameter {
                    name: "Hmin (m) for a LoS/NLoS or strongest-association channel",
                    value: 0.0,
                    valid: "> 0 when k > 1 or with the strongest association (unbounded path gains)",
                });
            }
            Kind::Channel(Box::new(Populations::new(net)))
        };
        let laws = ch
            .states(net.alpha(), net.fading().m)
            .iter()
            .map(|s| AmpLaw {
                m: n * s.m(),
                omega: n * omega,
            })
            .collect();
        Ok(Self {
            net,
            laws,
            sigma2: ch.normalized_noise(),
            kind,
        })
    }

    /// The model of `net` built from its populations even at the paper's channel (the
    /// single state, nearest association), which [`Self::new`] tabulates in closed form: the
    /// tests run the paper's channel through both and compare.
    #[cfg(test)]
    pub(crate) fn through_populations(net: &'a Network) -> Result<Self> {
        let mut model = Self::new(net)?;
        model.kind = Kind::Channel(Box::new(Populations::new(net)));
        Ok(model)
    }

    /// The conditioning nodes (x, weight × density): x = u_k for the nearest association,
    /// x = g_k (the k-th strongest average path gain) for the strongest.
    ///
    /// # Errors
    /// The strongest rule's errors.
    pub(crate) fn rule(&self) -> Result<Vec<(f64, f64)>> {
        match &self.kind {
            Kind::Channel(p)
                if self.net.channel().association() == Association::StrongestAverage =>
            {
                self.strongest_rule(p)
            }
            _ => Ok(self.net.exact_u_rule()),
        }
    }

    /// The conditional laws at the conditioning node x (see [`Self::rule`]); `product` =
    /// true forces the inner UAVs' product rule for the paper channel (the tests' reference).
    ///
    /// # Errors
    /// [`Error::Quadrature`] when the strongest association has no state at g.
    pub(crate) fn conditional(&self, x: f64, product: bool) -> Result<Conditional> {
        match &self.kind {
            Kind::Paper => {
                let (kth, inner) = if product {
                    let (kth, _) = self.net.signal_scales(x);
                    let inner = if self.net.k() > 1 {
                        self.net.inner_scales_product(x)
                    } else {
                        Vec::new()
                    };
                    (kth, inner)
                } else {
                    self.net.signal_scales(x)
                };
                Ok(Conditional {
                    kth: vec![kth],
                    inner: vec![inner],
                    interference: Interference::Beyond { u: x },
                })
            }
            Kind::Channel(p) => match self.net.channel().association() {
                Association::NearestHorizontal => Ok(self.nearest(p, x)),
                Association::StrongestAverage => self.strongest(p, x),
            },
        }
    }

    /// The conditionals of the nearest association at u_k = u.
    fn nearest(&self, p: &Populations, u: f64) -> Conditional {
        let ns = p.states().len();
        let rk = (u / self.net.lambda_pi()).sqrt();
        let mut kth = vec![Vec::new(); ns];
        for (h, wt) in self.net.heights().nodes() {
            for (xi, out) in kth.iter_mut().enumerate() {
                let pr = p.probability(xi, rk, h);
                if pr > 0.0 {
                    out.push((p.gain(xi, rk * rk + h * h).sqrt(), wt * pr));
                }
            }
        }
        let inner = if self.net.k() > 1 {
            Self::serving_population(p, |xi| Region {
                state: xi,
                r: (0.0, rk),
                w: (0.0, f64::INFINITY),
            })
        } else {
            vec![Vec::new(); ns]
        };
        let interference = self.interference_of(p, |xi| Region {
            state: xi,
            r: (rk, p.radius()),
            w: (0.0, f64::INFINITY),
        });
        Conditional {
            kth,
            inner,
            interference,
        }
    }

    /// The conditionals of the strongest association at the k-th strongest gain g.
    fn strongest(&self, p: &Populations, g: f64) -> Result<Conditional> {
        let ns = p.states().len();
        let w_star: Vec<f64> = (0..ns).map(|xi| p.w_star(xi, g)).collect();
        let weights = strongest_state_density(p, g);
        let total: f64 = weights.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return Err(Error::Quadrature {
                what: "law of the k-th strongest UAV's state (no state has UAVs at this path gain)",
                value: g,
                error: f64::NAN,
            });
        }
        let c = g.sqrt();
        let kth = weights
            .iter()
            .map(|&w| {
                if w > 0.0 {
                    vec![(c, w / total)]
                } else {
                    Vec::new()
                }
            })
            .collect();
        let inner = if self.net.k() > 1 {
            Self::serving_population(p, |xi| Region {
                state: xi,
                r: (0.0, p.radius()),
                w: (0.0, w_star[xi]),
            })
        } else {
            vec![Vec::new(); ns]
        };
        let interference = self.interference_of(p, |xi| Region {
            state: xi,
            r: (0.0, p.radius()),
            w: (w_star[xi], f64::INFINITY),
        });
        Ok(Conditional {
            kth,
            inner,
            interference,
        })
    }

    /// One serving term drawn from the populations `region(ξ)` (summed over the states): its
    /// scale mixture per state, c = √G_ξ(w), normalised to total weight 1.
    fn serving_population(p: &Populations, region: impl Fn(usize) -> Region) -> StateScales {
        let nodes: Vec<Vec<(f64, f64)>> = (0..p.states().len())
            .map(|xi| p.nodes(&region(xi)))
            .collect();
        let total: f64 = nodes.iter().flatten().map(|n| n.1).sum();
        nodes
            .into_iter()
            .enumerate()
            .map(|(xi, v)| {
                v.into_iter()
                    .map(|(w, mass)| (p.gain(xi, w).sqrt(), mass / total))
                    .collect()
            })
            .collect()
    }

    /// The interference of the populations `region(ξ)`: one Ψ table per state, the state's
    /// interferer power G_ξ(w)·Gamma(m_ξ, Ω/m_ξ), p = Ω·G_ξ/m_ξ.
    fn interference_of(&self, p: &Populations, region: impl Fn(usize) -> Region) -> Interference {
        let omega = self.net.fading().omega;
        let tables = p
            .states()
            .iter()
            .enumerate()
            .map(|(xi, st)| {
                let m = st.m();
                let nodes = p
                    .nodes(&region(xi))
                    .into_iter()
                    .map(|(w, mass)| (mass, omega * p.gain(xi, w) / m))
                    .collect();
                InterferenceTable::from_nodes(nodes, m)
            })
            .collect();
        let law = InterferenceLaw::new(tables);
        let moments = law.moments();
        let void = (-law.count()).exp();
        Interference::States { law, moments, void }
    }

    /// The strongest association's conditioning rule: v_k = Λ(G > g_k) ~ Gamma(k) on
    /// [0, min(k + 8√k + 12, λπR²)], the panels of [`Network::exact_u_rule`] (8 panels graded
    /// as (i/8)³, (i/8)⁵ at k = 1), mapped to ln g and split at every gain where the
    /// conditional laws kink (a state's w*(g) crossing h² or R² + h² at an end or knot h of
    /// the height law: there the k-th strongest's state law jumps for a fixed height — the
    /// LoS-to-NLoS switch of high-rise urban — or kinks), 12 Gauss–Legendre nodes in ln g per
    /// piece, as (g, weight·(dv/d ln g)·Gamma_k(v(g))).
    ///
    /// Why 12 nodes: noise-limited, the conditional coverage is a step in g of width
    /// ~1/√(N·m) in ln g (the serving gain concentrates with N antennas), sharper than the
    /// Gamma(k) density the panels are graded for. Against the independent Laplace-derivative
    /// route (`tests::k1_fixed_height_matches_the_laplace_derivative_route`: high-rise urban,
    /// k = 1, H = 100 m, λ = 1 /km², 10–20 dBm, N = 1 and 8), 6 nodes were up to 4.4e-4 off
    /// (N = 8, 10 dB; +9e-5 at 0 dB: the ~1e-4 that a 3.4·10⁷-drop simulation showed), 12
    /// nodes ≤ 4.3e-6, 24 nodes ≤ 2e-6.
    ///
    /// Why in ln g: the conditional laws are functions of g; nodes placed in v need g(v), a
    /// root search per node, while here v(g) and dv/d ln g come from the populations at g
    /// (the count of UAVs stronger than g and the density of gains at g), and only the ~8
    /// panel edges are found by a root search (their position only grades the panels).
    ///
    /// # Errors
    /// [`Error::Quadrature`] when a panel edge cannot be found.
    fn strongest_rule(&self, p: &Populations) -> Result<Vec<(f64, f64)>> {
        const PANELS: usize = 8;
        const POINTS: usize = 12;
        let k = self.net.k();
        let kf = k as f64;
        let v_top = (kf + 8.0 * kf.sqrt() + 12.0).min(self.net.mean_count());
        let grade = if k == 1 { 5 } else { 3 };
        let r2 = p.radius() * p.radius();
        let ns = p.states().len();
        let (x_lo, x_hi) = log_gain_bracket(p);
        let mut edges: Vec<f64> = vec![x_hi];
        for i in 1..=PANELS {
            let v = v_top * (i as f64 / PANELS as f64).powi(grade);
            edges.push(log_gain_for_count(p, v, (x_lo, x_hi))?);
        }
        let x_bottom = *edges.last().unwrap_or(&x_lo);
        for xi in 0..ns {
            for h in p.height_knots() {
                for w in [h * h, r2 + h * h] {
                    if w > 0.0 {
                        let x = p.gain(xi, w).ln();
                        if x > x_bottom && x < x_hi {
                            edges.push(x);
                        }
                    }
                }
            }
        }
        edges.sort_by(|a, b| b.total_cmp(a));
        edges.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1.0));
        let gl = cached_gauss_legendre(POINTS);
        let lg = ln_gamma(kf);
        let mut out = Vec::new();
        for pair in edges.windows(2) {
            let (hi, lo) = (pair[0], pair[1]);
            if hi <= lo {
                continue;
            }
            for (x, wx) in gl.on(lo, hi) {
                let g = x.exp();
                let v = count_stronger(p, g);
                let dv: f64 = strongest_state_density(p, g).iter().sum();
                let w = wx * dv * crate::distance::unit_gamma_density(kf, lg, v);
                out.push((g, w));
            }
        }
        Ok(out)
    }

    /// The interference's (E[I] (W), Var I (W²)) at a node.
    ///
    /// # Errors
    /// The paper channel's moment quadrature.
    pub(crate) fn interference_moments(&self, i: &Interference) -> Result<(f64, f64)> {
        match i {
            Interference::Beyond { u } => self.net.interference_mean_var_given(*u),
            Interference::States { moments, .. } => Ok(*moments),
        }
    }

    /// P(I = 0) at a node: e^{−mean number of interferers} (for the paper's channel the
    /// Poisson count beyond r_k on a disk; 0 on the plane).
    pub(crate) fn void_probability(&self, i: &Interference) -> f64 {
        match i {
            Interference::Beyond { u } => {
                let beyond = self.net.mean_count() - u;
                if beyond.is_finite() {
                    (-beyond.max(0.0)).exp()
                } else {
                    0.0
                }
            }
            Interference::States { void, .. } => *void,
        }
    }

    /// A point y (W) with 1 − F_I(y) ≤ [`UPPER_POINT_TAIL`] (from mean + 10 sd outward,
    /// `doublings` times), or ∞ when E[I] = 0 or none is found.
    ///
    /// # Errors
    /// The inversion's errors.
    pub(crate) fn upper_point(&self, i: &Interference, doublings: usize) -> Result<f64> {
        if let Interference::Beyond { u } = i
            && doublings == 6
        {
            return self.net.interference_upper_point(*u);
        }
        let (mean, var) = self.interference_moments(i)?;
        if mean <= 0.0 {
            return Ok(f64::INFINITY);
        }
        let y0 = mean + 10.0 * var.sqrt();
        let mut cache = None;
        let mut y = y0;
        for _ in 0..doublings {
            if 1.0 - self.cdf(i, &mut cache, y, y0)? <= UPPER_POINT_TAIL {
                return Ok(y);
            }
            y = mean + 2.0 * (y - mean);
        }
        Ok(f64::INFINITY)
    }

    /// F_I(y) (y > 0, W) at a node: for the paper's channel by a table valid down to the
    /// grid bottom `y_bottom` (W), rebuilt in `cache` when it does not cover y; for a link
    /// model by its per-state tables.
    ///
    /// # Errors
    /// The inversion's errors.
    pub(crate) fn cdf(
        &self,
        i: &Interference,
        cache: &mut Option<(f64, InterferenceTable)>,
        y: f64,
        y_bottom: f64,
    ) -> Result<f64> {
        match i {
            Interference::Beyond { u } => {
                if let Some((y_min, table)) = cache
                    && *y_min <= y
                {
                    return table.cdf(y);
                }
                let y_min = y_bottom.min(y);
                let table = InterferenceTable::new(self.net, *u, euler_max_abs_s(y_min))?;
                let v = table.cdf(y)?;
                *cache = Some((y_min, table));
                Ok(v)
            }
            Interference::States { law, .. } => law.cdf(y),
        }
    }

    /// Σ over states of Σ w·P(c·A_ξ ≤ x) of a per-state mixture at x ≥ 0.
    pub(crate) fn mass_below(&self, sc: &StateScales, x: f64) -> f64 {
        sc.iter()
            .zip(&self.laws)
            .map(|(s, l)| super::density::mixture_mass_below(s, (l.m, l.omega), x))
            .sum()
    }
}

/// Λ(G > g): the mean number of UAVs on the disk whose average path gain exceeds g.
fn count_stronger(p: &Populations, g: f64) -> f64 {
    (0..p.states().len())
        .map(|xi| {
            p.count(&Region {
                state: xi,
                r: (0.0, p.radius()),
                w: (0.0, p.w_star(xi, g)),
            })
        })
        .sum()
}

/// Per state ξ, −dΛ_ξ(G > g)/d ln g = λπ·ρ_ξ(w*)·w*·2/α_ξ (w* = w*_ξ(g)): the density in
/// ln g of the gains of state ξ at g, which is the k-th strongest's state law at g up to
/// normalisation (the mapping theorem), and whose sum is dv/d ln g.
fn strongest_state_density(p: &Populations, g: f64) -> Vec<f64> {
    let pil = p.pil();
    (0..p.states().len())
        .map(|xi| {
            let ws = p.w_star(xi, g);
            let reg = Region {
                state: xi,
                r: (0.0, p.radius()),
                w: (0.0, f64::INFINITY),
            };
            pil * p.density(&reg, ws) * ws * 2.0 / p.states()[xi].alpha()
        })
        .collect()
}

/// The range of ln g (g the average path gain) over the disk and the heights: [ln of the
/// weakest gain at (R, Hmax), ln of the strongest at (0, Hmin)].
fn log_gain_bracket(p: &Populations) -> (f64, f64) {
    let (hmin, hmax) = p.height_range();
    let r2 = p.radius() * p.radius();
    let ns = p.states().len();
    let g_max = (0..ns)
        .map(|xi| p.gain(xi, (hmin * hmin).max(1e-300)))
        .fold(0.0, f64::max);
    let g_min = (0..ns)
        .map(|xi| p.gain(xi, r2 + hmax * hmax))
        .fold(f64::INFINITY, f64::min);
    (g_min.ln(), g_max.ln())
}

/// ln g with Λ(G > g) = v, g within e^{x_lo…x_hi}: bisection safeguarded by the bracket with
/// Newton steps from the density dΛ/d ln g (at most 100 steps; to 1e-12 in ln g).
///
/// # Errors
/// [`Error::Quadrature`] when the count is not monotone in the bracket or the search does not
/// converge.
fn log_gain_for_count(p: &Populations, v: f64, (x_lo, x_hi): (f64, f64)) -> Result<f64> {
    // Λ decreases in g: f(x) = Λ(e^x) − v is positive at x_lo, negative at x_hi.
    let (mut lo, mut hi) = (x_lo - 1e-9, x_hi + 1e-9);
    let mut x = 0.5 * (lo + hi);
    for _ in 0..100 {
        let g = x.exp();
        let f = count_stronger(p, g) - v;
        if f > 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let d: f64 = strongest_state_density(p, g).iter().sum();
        let newton = x + f / d;
        let next = if d > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 1e-12 * x.abs().max(1.0) || hi - lo <= 1e-12 * x.abs().max(1.0) {
            return Ok(next);
        }
        x = next;
    }
    Err(Error::Quadrature {
        what: "strongest association: the path gain of a conditioning count",
        value: v,
        error: hi - lo,
    })
}

#[cfg(test)]
mod tests;
