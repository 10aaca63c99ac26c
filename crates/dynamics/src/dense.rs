//! Dense output of one accepted step and observers of every step.
//!
//! An [`Observer`] passed to [`crate::integrate_observed`] sees the initial state, every
//! accepted step ([`Step`]) and both limits of the state at every impulse instant. It is how a
//! caller measures something on the integrator's own steps (a settling time, a largest speed)
//! instead of on the recorded output times, so that the measurement does not depend on how
//! often the trajectory is recorded.
//!
//! [`Step::poly`] gives a linear functional of the state as a polynomial in θ = (t − t₀)/h
//! on the step:
//! * Dormand–Prince (RK45): Shampine's (1986) continuous extension of order 4, the one of
//!   Hairer's `dopri5` (`CONTD5`); its error is of the order of the step's local error, so it
//!   stays within the tolerance the step was accepted at;
//! * RK4: the cubic Hermite interpolant of the end values and end derivatives, of order 3
//!   (error ≤ h⁴·max|x⁗|/384 per component);
//! * Euler–Maruyama, or an observer that did not ask for derivatives ([`Observer::dense`]):
//!   linear interpolation (a Wiener path has no derivative to interpolate with).

/// Something that watches an integration: the initial state, every accepted step and both
/// limits of the state at each impulse. Every method has a default that does nothing.
pub trait Observer {
    /// Whether [`Step::poly`] should be of the method's order: for RK4 it costs one more
    /// right-hand-side evaluation per step (the derivative at the step's end). Default: no
    /// (linear interpolation).
    fn dense(&self) -> bool {
        false
    }
    /// The initial state x(t₀).
    fn start(&mut self, _t0: f64, _x0: &[f64]) {}
    /// One accepted step, after the system's [`crate::System::project`].
    fn step(&mut self, _step: &Step<'_>) {}
    /// An impulse at `t`: the left limit x(t_k) and the right limit x(t_k⁺) = J(t_k, x(t_k)).
    fn jump(&mut self, _t: f64, _before: &[f64], _after: &[f64]) {}
}

/// The observer that observes nothing (what [`crate::integrate`] uses).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl Observer for NoObserver {}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn dense(&self) -> bool {
        (**self).dense()
    }
    fn start(&mut self, t0: f64, x0: &[f64]) {
        (**self).start(t0, x0);
    }
    fn step(&mut self, step: &Step<'_>) {
        (**self).step(step);
    }
    fn jump(&mut self, t: f64, before: &[f64], after: &[f64]) {
        (**self).jump(t, before, after);
    }
}

/// Two observers watching the same integration, the first first.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn dense(&self) -> bool {
        self.0.dense() || self.1.dense()
    }
    fn start(&mut self, t0: f64, x0: &[f64]) {
        self.0.start(t0, x0);
        self.1.start(t0, x0);
    }
    fn step(&mut self, step: &Step<'_>) {
        self.0.step(step);
        self.1.step(step);
    }
    fn jump(&mut self, t: f64, before: &[f64], after: &[f64]) {
        self.0.jump(t, before, after);
        self.1.jump(t, before, after);
    }
}

/// One accepted step from (t₀, x₀) to (t₁, x₁) with its continuous extension.
#[derive(Clone, Copy, Debug)]
pub struct Step<'a> {
    /// Start of the step (s).
    pub t0: f64,
    /// End of the step (s).
    pub t1: f64,
    /// State at t₀.
    pub x0: &'a [f64],
    /// State at t₁ (after the system's projection).
    pub x1: &'a [f64],
    pub(crate) derivatives: Option<Derivatives<'a>>,
}

/// End derivatives (state units per s) and the quartic correction of Shampine's extension
/// (state units; `None` for the cubic Hermite interpolant).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Derivatives<'a> {
    pub(crate) dx0: &'a [f64],
    pub(crate) dx1: &'a [f64],
    pub(crate) quartic: Option<&'a [f64]>,
}

impl Step<'_> {
    /// The step length h = t₁ − t₀ (s).
    pub fn h(&self) -> f64 {
        self.t1 - self.t0
    }

    /// The polynomial order of [`Self::poly`]: 4 (Dormand–Prince), 3 (Hermite) or 1 (linear).
    pub fn order(&self) -> usize {
        match self.derivatives {
            Some(Derivatives {
                quartic: Some(_), ..
            }) => 4,
            Some(_) => 3,
            None => 1,
        }
    }

    /// The linear functional y = Σ w·x_i (`weights` = (index i, weight w)) over the step, as a
    /// polynomial in θ = (t − t₀)/h ∈ [0, 1]: y(0) = y(x₀) and y(1) = y(x₁) exactly (up to
    /// rounding), in between the continuous extension described in the module docs.
    ///
    /// In Hairer's form y(θ) = r₁ + θ(r₂ + (1 − θ)(r₃ + θ(r₄ + (1 − θ)r₅))) with r₁ = y₀,
    /// r₂ = y₁ − y₀, r₃ = h·y′₀ − r₂, r₄ = r₂ − h·y′₁ − r₃ and r₅ the quartic correction (0 for
    /// the Hermite cubic); expanded here into powers of θ.
    pub fn poly(&self, weights: &[(usize, f64)]) -> Poly {
        let dot = |v: &[f64]| weights.iter().map(|&(i, w)| w * v[i]).sum::<f64>();
        let (y0, y1) = (dot(self.x0), dot(self.x1));
        let r2 = y1 - y0;
        let Some(d) = self.derivatives else {
            return Poly::new([y0, r2, 0.0, 0.0, 0.0]);
        };
        let h = self.h();
        let r3 = h * dot(d.dx0) - r2;
        let r4 = r2 - h * dot(d.dx1) - r3;
        let r5 = d.quartic.map_or(0.0, dot);
        Poly::new([y0, r2 + r3, -r3 + r4 + r5, -r4 - 2.0 * r5, r5])
    }

    /// The interpolated state at t ∈ [t₀, t₁] (s), written into `out`.
    pub fn state_at(&self, t: f64, out: &mut [f64]) {
        let h = self.h();
        let theta = if h > 0.0 { (t - self.t0) / h } else { 1.0 };
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.poly(&[(i, 1.0)]).eval(theta);
        }
    }
}

/// A polynomial of degree ≤ 4 in θ, c₀ + c₁θ + … + c₄θ⁴, with the root searches a crossing
/// detector needs on [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Poly {
    c: [f64; 5],
}

/// Bisection steps of a root search: 2⁻²⁰⁰ of the interval is far below the double spacing,
/// so the search always ends on adjacent doubles first (a bound, not the usual exit).
const BISECTIONS: usize = 200;

impl Poly {
    /// The polynomial with coefficients `c` (constant term first).
    pub fn new(c: [f64; 5]) -> Self {
        Self { c }
    }

    /// The coefficients, constant term first.
    pub fn coefficients(&self) -> [f64; 5] {
        self.c
    }

    /// p(θ) by Horner's rule.
    pub fn eval(&self, theta: f64) -> f64 {
        self.c.iter().rev().fold(0.0, |acc, &c| acc * theta + c)
    }

    /// p′.
    pub fn derivative(&self) -> Self {
        let c = self.c;
        Self::new([c[1], 2.0 * c[2], 3.0 * c[3], 4.0 * c[4], 0.0])
    }

    /// p − s (a shift of the constant term).
    pub fn shifted(&self, s: f64) -> Self {
        let mut c = self.c;
        c[0] -= s;
        Self::new(c)
    }

    fn degree(&self) -> usize {
        self.c.iter().rposition(|&c| c != 0.0).unwrap_or(0)
    }

    /// The points of (a, b) where p changes sign, increasing: each is bracketed between
    /// consecutive roots of p′ (p is monotone in between) and located by bisection to adjacent
    /// doubles. Roots where p touches zero without changing sign are not reported.
    pub fn sign_changes(&self, a: f64, b: f64) -> Vec<f64> {
        let mut out = Vec::new();
        if a.partial_cmp(&b) != Some(std::cmp::Ordering::Less) || self.degree() == 0 {
            return out;
        }
        let mut knots = vec![a];
        knots.extend(self.derivative().sign_changes(a, b));
        knots.push(b);
        for w in knots.windows(2) {
            let (lo, hi) = (w[0], w[1]);
            // Inner knots are extrema of p: a zero there is touched, not crossed.
            let (flo, fhi) = (self.eval(lo), self.eval(hi));
            if flo != 0.0 && fhi != 0.0 && (flo < 0.0) != (fhi < 0.0) {
                out.push(self.bisect(lo, hi, flo < 0.0));
            }
        }
        out
    }

    /// The root in (lo, hi) of a p that is negative at lo iff `rising`, by bisection.
    fn bisect(&self, mut lo: f64, mut hi: f64, rising: bool) -> f64 {
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if (self.eval(mid) < 0.0) == rising {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// sup{θ ∈ [a, b] : |p(θ)| > level}, or `None` if |p| ≤ level on all of [a, b]
    /// (`level` ≥ 0). Exact for the polynomial up to the bisection's final interval (adjacent
    /// doubles): [a, b] is cut at the sign changes of p′ into pieces where p is monotone, and
    /// the last piece that starts above the level holds the crossing.
    pub fn last_above(&self, level: f64, a: f64, b: f64) -> Option<f64> {
        if a.partial_cmp(&b)
            .is_none_or(|o| o == std::cmp::Ordering::Greater)
        {
            return None;
        }
        if self.eval(b).abs() > level {
            return Some(b);
        }
        let mut knots = vec![a];
        knots.extend(self.derivative().sign_changes(a, b));
        knots.push(b);
        for w in knots.windows(2).rev() {
            let (lo, hi) = (w[0], w[1]);
            // |p(hi)| ≤ level here (checked at b, or found on the piece after this one).
            let plo = self.eval(lo);
            if plo > level {
                let q = self.shifted(level);
                return Some(q.bisect(lo, hi, false));
            }
            if plo < -level {
                let q = self.shifted(-level);
                return Some(q.bisect(lo, hi, true));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_changes_of_a_quartic_with_known_roots() {
        // (θ − 0.1)(θ − 0.35)(θ − 0.6)(θ − 0.9), expanded.
        let r = [0.1, 0.35, 0.6, 0.9];
        let mut c = [1.0, 0.0, 0.0, 0.0, 0.0];
        for &z in &r {
            // multiply by (θ − z)
            let mut n = [0.0; 5];
            for k in 0..5 {
                if k > 0 {
                    n[k] += c[k - 1];
                }
                n[k] -= z * c[k];
            }
            c = n;
        }
        let p = Poly::new(c);
        let s = p.sign_changes(0.0, 1.0);
        assert_eq!(s.len(), 4, "{s:?}");
        for (a, b) in s.iter().zip(r) {
            assert!((a - b).abs() < 1e-14, "{a} vs {b}");
        }
        // A double root (θ − 0.5)² is touched, not crossed: none reported.
        let d = Poly::new([0.25, -1.0, 1.0, 0.0, 0.0]);
        assert!(d.sign_changes(0.0, 1.0).is_empty());
    }

    #[test]
    fn last_above_against_closed_forms() {
        // p = 1 − 2θ: |p| > 0.5 on [0, 0.25) ∪ (0.75, 1]: the sup is 1.
        let p = Poly::new([1.0, -2.0, 0.0, 0.0, 0.0]);
        assert_eq!(p.last_above(0.5, 0.0, 1.0), Some(1.0));
        // On [0, 0.7] the last crossing is θ = 0.25.
        assert!((p.last_above(0.5, 0.0, 0.7).unwrap() - 0.25).abs() < 1e-15);
        // p = θ(1 − θ) peaks at 0.25: above 0.24 on (0.4, 0.6), never above 0.3.
        let q = Poly::new([0.0, 1.0, -1.0, 0.0, 0.0]);
        assert!((q.last_above(0.24, 0.0, 1.0).unwrap() - 0.6).abs() < 1e-12);
        assert_eq!(q.last_above(0.3, 0.0, 1.0), None);
        // Negative excursions count: −4θ(1 − θ) is below −0.75 on (0.25, 0.75).
        let n = Poly::new([0.0, -4.0, 4.0, 0.0, 0.0]);
        assert!((n.last_above(0.75, 0.0, 1.0).unwrap() - 0.75).abs() < 1e-12);
    }
}
