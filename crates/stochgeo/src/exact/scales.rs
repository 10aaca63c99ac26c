//! The amplitude scale mixtures of the serving UAVs given u_k: the k-th UAV's (one node per
//! height) and an inner UAV's (a Gauss rule for the law of w = v + λπh², or the product rule).

use super::{INNER_POINTS, Scales, W_POINTS, gauss_legendre};
use crate::network::{HeightLaw, Network};

impl Network {
    pub(crate) fn signal_scales(&self, u: f64) -> (Scales, Scales) {
        let lp = self.lambda_pi();
        let a = self.alpha();
        let nodes = self.heights().nodes();
        let c_of = |v: f64, h: f64| lp.powf(a / 4.0) * (v + lp * h * h).powf(-a / 4.0);
        let kth = nodes.iter().map(|&(h, w)| (c_of(u, h), w)).collect();
        let inner = if self.k() > 1 {
            self.inner_scales_by_w(u)
                .unwrap_or_else(|| self.inner_scales_product(u))
        } else {
            Vec::new()
        };
        (kth, inner)
    }

    /// The inner UAV's scale mixture by the product rule: [`INNER_POINTS`] Gauss–Legendre
    /// nodes in v ∈ [0, u] × the height law's nodes (the route's earlier rule; the reference of the tests of [`Self::inner_scales_by_w`]).
    pub(crate) fn inner_scales_product(&self, u: f64) -> Scales {
        let lp = self.lambda_pi();
        let a = self.alpha();
        let nodes = self.heights().nodes();
        let c_of = |v: f64, h: f64| lp.powf(a / 4.0) * (v + lp * h * h).powf(-a / 4.0);
        gauss_legendre(INNER_POINTS)
            .on(0.0, u)
            .flat_map(|(v, wv)| nodes.iter().map(move |&(h, wh)| (v, h, wv / u * wh)))
            .map(|(v, h, w)| (c_of(v, h), w))
            .collect()
    }

    /// The inner UAV's scale mixture as a Gauss rule for the law of w = v + λπh²
    /// (v ~ U[0, u], h ~ U[a, b], 0 < a < b), or `None` for other height laws (or when the rule
    /// would need more nodes than the product rule).
    ///
    /// Method. With L = λπ and F(x) = clamp((x − a)/(b − a), 0, 1) the height CDF, w has the
    /// density p(w) = [F(√(w/L)) − F(√((w − u)⁺/L))]/u on [La², Lb² + u], continuous with
    /// kinks at La², Lb², La² + u, Lb² + u. Between consecutive kinks p is analytic: below
    /// La² + u the second term is 0 and the first is affine in √w, so in x = ln w the
    /// integrand p(w)·w·g(w) has no singularity at finite x; at and above La² + u the
    /// variable is x = ln(w − u), where √(w − u) = e^{x/2} is entire and √w = √(u + e^x) has
    /// its branch points at Im x = ±π (the √(w − u) branch point, which may lie within
    /// La² of the piece, is moved to x = −∞). Each piece is cut into panels of width
    /// H = min(1, 2.5·σ) in x with [`W_POINTS`] Gauss–Legendre nodes, σ = (4/α)·sd(ln‖h‖) ≈
    /// (2/α)·√(1/m + 1/(2m²)) the width in ln w over which a Nakagami amplitude density
    /// f_c(t) changes at fixed t (c ∝ w^{−α/4}; the bound ψ′(m) ≤ 1/m + 1/(2m²) + 1/(6m³)
    /// without the last term, a sizing rule only). The integrands g(w) = f_{c(w)}(t) are then
    /// analytic in a strip of half-width ~σ around each panel, so the rule converges
    /// geometrically; its error is measured, not assumed: the tests compare the coverage and
    /// the rate with the product rule (≤ 1e-7, ≤ 1e-6 nats), the mixture's moments E[c^p]
    /// with a 256 × 96-node product rule, and the total weight with 1 (1e-13).
    pub(super) fn inner_scales_by_w(&self, u: f64) -> Option<Scales> {
        let HeightLaw::Uniform { min: a, max: b } = *self.heights() else {
            return None;
        };
        if !(a > 0.0 && b > a && u > 0.0) {
            return None;
        }
        let l = self.lambda_pi();
        let alpha = self.alpha();
        let m = self.fading().m;
        let c_of = |w: f64| l.powf(alpha / 4.0) * w.powf(-alpha / 4.0);
        let cdf_h = |h2: f64| ((h2 / l).sqrt() - a) / (b - a);
        let big_f = |h2: f64| cdf_h(h2).clamp(0.0, 1.0);
        // F(√((e + u)/L)) − F(√(e/L)) without cancellation when u ≪ e and neither end is
        // clamped: √x − √y = (x − y)/(√x + √y) (the subtraction lost up to e/u of relative
        // precision: 1e-12 of the total weight at u_k = 1e-3 in a dense network).
        let big_f_diff = |e: f64| {
            let (hi, lo) = (cdf_h(e + u), cdf_h(e));
            if hi <= 1.0 && lo >= 0.0 {
                (u / l) / (((e + u) / l).sqrt() + (e / l).sqrt()) / (b - a)
            } else {
                hi.clamp(0.0, 1.0) - lo.clamp(0.0, 1.0)
            }
        };
        let (wa, wb) = (l * a * a, l * b * b);
        let mut kinks = [wa, wb, wa + u, wb + u];
        kinks.sort_by(f64::total_cmp);
        let sigma = (2.0 / alpha) * (1.0 / m + 0.5 / (m * m)).sqrt();
        let width = (2.5 * sigma).min(1.0);
        let gl = gauss_legendre(W_POINTS);
        let cap = INNER_POINTS * self.heights().nodes().len();
        let mut out = Vec::new();
        for pair in kinks.windows(2) {
            let (lo, hi) = (pair[0], pair[1]);
            if hi <= lo {
                continue;
            }
            // Below La² + u: x = ln w (the second term of p is 0); above: x = ln(w − u).
            let shifted = lo >= wa + u;
            let (x_lo, x_hi) = if shifted {
                ((lo - u).max(wa).ln(), (hi - u).ln())
            } else {
                (lo.ln(), hi.ln())
            };
            if x_hi <= x_lo {
                continue;
            }
            let panels = ((x_hi - x_lo) / width).ceil().max(1.0) as usize;
            if out.len() + panels * W_POINTS > cap {
                return None;
            }
            let h = (x_hi - x_lo) / panels as f64;
            for k in 0..panels {
                let p_lo = x_lo + k as f64 * h;
                for (x, gw) in gl.on(p_lo, p_lo + h) {
                    let e = x.exp();
                    let (w, dens) = if shifted {
                        (u + e, big_f_diff(e) / u)
                    } else {
                        (e, big_f(e) / u)
                    };
                    // dw = e^x dx in both variables.
                    out.push((c_of(w), gw * e * dens));
                }
            }
        }
        Some(out)
    }
}
