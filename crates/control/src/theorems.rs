//! The theorems' conditions, computed: Theorem 1 (`Eq: thm`) and Theorem 2 (`Eq: C2-thm1`,
//! `Eq: C2-thm1-parameter1`, `Eq: C2-thm1-parameter2`, `Eq: C2-thm2`), the latter with what the
//! speed limit changes: the smallest impulse gain for which the condition can hold, the error
//! radius inside which the speed limit never binds, and the condition checked impulse by
//! impulse along a run ([`theorem2_along`]).
//!
//! Dense linear algebra runs in faer (LU solve, self-adjoint eigenvalues), so n = 1 000
//! followers is a matter of seconds. The Kronecker factor ⊗ I_m only repeats eigenvalues m
//! times, so all spectra are computed on the n×n (or 2n×2n) factor.

use crate::graph::Graph;
use crate::{Error, Result};
use faer::prelude::*;
use faer::{Mat, Side};
use serde::{Deserialize, Serialize};

fn to_faer(m: &nalgebra::DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

fn sym_eigs(m: &Mat<f64>) -> Result<Vec<f64>> {
    m.self_adjoint_eigenvalues(Side::Lower)
        .map_err(|_| Error::Numerical("self-adjoint eigenvalue decomposition did not converge"))
}

/// Theorem 1's quantities.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Theorem1 {
    /// Lipschitz constants (ρ₁, ρ₂).
    pub rho: (f64, f64),
    /// d = max{3ρ₁ + ρ₂, ρ₁ + 3ρ₂ + 2}.
    pub d: f64,
    /// q = (L + B)⁻¹·1.
    pub q: Vec<f64>,
    /// λ_max(P), P = Diag{1/q_i}.
    pub lambda_max_p: f64,
    /// λ_min(Q), Q = P(L + B) + (L + B)ᵀP.
    pub lambda_min_q: f64,
    /// The bound: formation is guaranteed for c > d·λ_max(P)/λ_min(Q).
    pub c_min: f64,
    /// The appendix's positive-definiteness condition for R alone: c > λ_max(P)/λ_min(Q).
    pub c_min_r_positive: f64,
}

/// Theorem 1 for a graph and Lipschitz constants.
///
/// # Errors
/// L + B singular, q with a non-positive entry (then P is not defined), Q not positive
/// definite, or a failed decomposition.
pub fn theorem1(graph: &Graph, rho1: f64, rho2: f64) -> Result<Theorem1> {
    let n = graph.len();
    let lb = to_faer(&graph.laplacian_plus_pinning());
    let ones = Mat::<f64>::from_fn(n, 1, |_, _| 1.0);
    let q = lb.partial_piv_lu().solve(&ones);
    let q: Vec<f64> = (0..n).map(|i| q[(i, 0)]).collect();
    if let Some(&bad) = q.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        return Err(Error::Numerical(if bad.is_finite() {
            "q = (L+B)^-1 1 has a non-positive entry"
        } else {
            "L + B is singular"
        }));
    }
    let p: Vec<f64> = q.iter().map(|x| 1.0 / x).collect();
    let qm = Mat::<f64>::from_fn(n, n, |i, j| p[i] * lb[(i, j)] + lb[(j, i)] * p[j]);
    let eigs = sym_eigs(&qm)?;
    let lambda_min_q = eigs[0];
    if lambda_min_q <= 0.0 {
        return Err(Error::Numerical(
            "Q = P(L+B) + (L+B)^T P is not positive definite",
        ));
    }
    let lambda_max_p = p.iter().copied().fold(f64::MIN, f64::max);
    let d = (3.0 * rho1 + rho2).max(rho1 + 3.0 * rho2 + 2.0);
    Ok(Theorem1 {
        rho: (rho1, rho2),
        d,
        q,
        lambda_max_p,
        lambda_min_q,
        c_min: d * lambda_max_p / lambda_min_q,
        c_min_r_positive: lambda_max_p / lambda_min_q,
    })
}

/// Theorem 2's quantities for one impulse gain ℓ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Theorem2 {
    /// λ_max((G^F)ᵀ + G^F) with G^F as printed, [[0, I], [cL, cL]].
    pub lambda_sym_printed: f64,
    /// λ_max((G^F)ᵀ + G^F) with the sign that `Eq: C2-leader-d` implies, [[0, I], [−cL, −cL]].
    pub lambda_sym_derived: f64,
    /// η of `Eq: C2-thm1-parameter1` with the printed G^F, reading "max{[·], 1}" as
    /// max{λ_max(·), 1}.
    pub eta_printed: f64,
    /// η with the derived sign.
    pub eta_derived: f64,
    /// β_k as printed: max λ_max(I + H) = 1 − ℓ.
    pub beta_printed: f64,
    /// β_k as the proof (`Eq: proof-c2-tkplus`) uses it: λ_max((I + H)ᵀ(I + H)) = (1 − ℓ)².
    pub beta_proof: f64,
    /// The admissible ρ range of `Eq: C2-thm1`, 1 < ρ < e^{−ητ}/β, for (printed η, printed β).
    pub rho_max_printed: f64,
    /// The same for (derived η, proof β).
    pub rho_max_derived: f64,
    /// R_Q of `Eq: C2-thm2` (m), with ε = 0.
    pub radius_q: f64,
    /// The smallest ℓ for which some ρ > 1 satisfies `Eq: C2-thm1` with the printed η and
    /// β = 1 − ℓ: ℓ > 1 − e^{−ητ}. An impulse the saturation or the speed limit cuts to
    /// ℓ_k ≤ this breaks the theorem's "for all k".
    pub ell_critical_printed: f64,
    /// The same with the derived η and β = (1 − ℓ)²: ℓ > 1 − e^{−ητ/2}.
    pub ell_critical_derived: f64,
    /// R_sat (m) = (vmax − ‖v_g‖∞)·τ/(τ + ℓ), 0 if the UE is faster than vmax: while every
    /// agent's position and velocity errors are within R_sat, neither the speed limit between
    /// impulses nor its terms in ℓ bind (docs/model.md, "Swarm tracking"), so the swarm
    /// follows the paper's dynamics exactly and Theorem 2 holds as printed inside Q whenever
    /// R_Q ≤ R_sat.
    pub saturation_free_radius: f64,
}

/// Inputs of Theorem 2 (sup norms are over the trajectory, m/s²).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Theorem2Inputs {
    /// Coupling gain c.
    pub c: f64,
    /// Impulse interval τ (s).
    pub tau: f64,
    /// Impulse gain ℓ ∈ [0, 1].
    pub ell: f64,
    /// ‖F(t)‖_∞ (followers' intrinsic dynamics).
    pub f_followers: f64,
    /// ‖f₀(t)‖_∞ (leader).
    pub f_leader: f64,
    /// ‖g(t)‖_∞ (UE dynamics).
    pub g_ue: f64,
    /// R₀, the radius of Q₀ (m).
    pub r0: f64,
    /// The UAVs' speed limit vmax (m/s), > 0 (+∞: none).
    pub vmax: f64,
    /// ‖v_g‖∞, the UE's largest speed (m/s), ≥ 0.
    pub ue_speed: f64,
}

/// Theorem 2 for a graph.
///
/// # Errors
/// τ ≤ 0, ℓ outside [0, 1], a failed decomposition.
pub fn theorem2(graph: &Graph, inp: &Theorem2Inputs) -> Result<Theorem2> {
    if !(inp.tau > 0.0 && inp.tau.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "impulse interval τ (s)",
            value: inp.tau,
            valid: "> 0 and finite",
        });
    }
    if !(0.0..=1.0).contains(&inp.ell) {
        return Err(Error::InvalidParameter {
            name: "impulse gain ℓ",
            value: inp.ell,
            valid: "in [0, 1]",
        });
    }
    if inp.vmax.is_nan() || inp.vmax <= 0.0 {
        return Err(Error::InvalidParameter {
            name: "speed limit vmax (m/s)",
            value: inp.vmax,
            valid: "> 0",
        });
    }
    if !(inp.ue_speed >= 0.0 && inp.ue_speed.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "UE speed (m/s)",
            value: inp.ue_speed,
            valid: ">= 0 and finite",
        });
    }
    let n = graph.len();
    let l = graph.laplacian();
    let sym = |sign: f64| -> Result<f64> {
        // G = [[0, I], [s·cL, s·cL]]; G + Gᵀ = [[0, I + s·cLᵀ], [I + s·cL, s·c(L + Lᵀ)]].
        let m = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| {
            let (bi, ii, bj, jj) = (i / n, i % n, j / n, j % n);
            let g = |bi: usize, ii: usize, bj: usize, jj: usize| match (bi, bj) {
                (0, 0) => 0.0,
                (0, 1) => f64::from(u8::from(ii == jj)),
                _ => sign * inp.c * l[(ii, jj)],
            };
            g(bi, ii, bj, jj) + g(bj, jj, bi, ii)
        });
        Ok(*sym_eigs(&m)?.last().expect("non-empty"))
    };
    let (lp, ld) = (sym(1.0)?, sym(-1.0)?);
    let tail = 2.0 * inp.f_followers.max(inp.f_leader) + 2.0 * inp.g_ue;
    let (eta_p, eta_d) = (lp.max(1.0) + tail, ld.max(1.0) + tail);
    let beta_p = 1.0 - inp.ell;
    let beta_q = beta_p * beta_p;
    let rho_max = |eta: f64, beta: f64| {
        if beta > 0.0 {
            (-eta * inp.tau).exp() / beta
        } else {
            f64::INFINITY
        }
    };
    let fg = inp.f_leader + inp.g_ue;
    let radius_q = inp.r0 + (fg * inp.tau).max(inp.r0 * inp.tau + 0.5 * fg * inp.tau * inp.tau);
    let saturation_free_radius =
        ((inp.vmax - inp.ue_speed) * inp.tau / (inp.tau + inp.ell)).max(0.0);
    Ok(Theorem2 {
        lambda_sym_printed: lp,
        lambda_sym_derived: ld,
        eta_printed: eta_p,
        eta_derived: eta_d,
        beta_printed: beta_p,
        beta_proof: beta_q,
        rho_max_printed: rho_max(eta_p, beta_p),
        rho_max_derived: rho_max(eta_d, beta_q),
        radius_q,
        ell_critical_printed: -(-eta_p * inp.tau).exp_m1(),
        ell_critical_derived: -(-0.5 * eta_d * inp.tau).exp_m1(),
        saturation_free_radius,
    })
}

/// Theorem 2's condition `Eq: C2-thm1` impulse by impulse along a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Theorem2Along {
    /// Impulses that acted (ℓ_k > 0: some agent outside Q₀).
    pub acting: usize,
    /// The smallest ℓ_k among them (1 if none acted).
    pub min_ell: f64,
    /// Acting impulses with ℓ_k ≤ [`Theorem2::ell_critical_printed`].
    pub failing_printed: usize,
    /// Acting impulses with ℓ_k ≤ [`Theorem2::ell_critical_derived`].
    pub failing_derived: usize,
}

/// Checks `Eq: C2-thm1` at every acting impulse of a run whose applied gains are `ells` (one
/// per impulse, 0 where no agent was outside Q₀ and Lemma 2 instead of the condition applies):
/// the theorem needs ρ > 1 with η·τ + ln(ρβ_k) < 0 for all k, i.e. ℓ_k above the critical
/// gain at every acting impulse; ρ can then be min_k e^{−ητ}/β_k.
pub fn theorem2_along(t: &Theorem2, ells: &[f64]) -> Theorem2Along {
    let acting: Vec<f64> = ells.iter().copied().filter(|&l| l > 0.0).collect();
    Theorem2Along {
        acting: acting.len(),
        min_ell: acting.iter().copied().fold(1.0, f64::min),
        failing_printed: acting
            .iter()
            .filter(|&&l| l <= t.ell_critical_printed)
            .count(),
        failing_derived: acting
            .iter()
            .filter(|&&l| l <= t.ell_critical_derived)
            .count(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn theorem1_against_nalgebra() {
        // Independent computation with nalgebra (LU, symmetric eigen); d = max{3ρ₁+ρ₂, ρ₁+3ρ₂+2} = 2.0001.
        let g = Graph::case_study();
        let t = theorem1(&g, 1e-4, 0.0).unwrap();
        let lb = g.laplacian_plus_pinning();
        let q = lb
            .clone()
            .lu()
            .solve(&nalgebra::DVector::from_element(3, 1.0))
            .unwrap();
        let p = DMatrix::from_diagonal(&q.map(|x| 1.0 / x));
        let qm = &p * &lb + lb.transpose() * &p;
        let ev = qm.symmetric_eigen().eigenvalues;
        let lmin = ev.iter().copied().fold(f64::MAX, f64::min);
        let pmax = p.diagonal().max();
        for i in 0..3 {
            assert!((t.q[i] - q[i]).abs() < 1e-12);
        }
        assert!((t.lambda_min_q - lmin).abs() < 1e-12);
        assert!((t.c_min - 2.0001 * pmax / lmin).abs() < 1e-12 * t.c_min);
    }

    #[test]
    fn theorem2_limits() {
        let g = Graph::case_study();
        let inp = Theorem2Inputs {
            c: 0.0,
            tau: 0.02,
            ell: 0.5,
            f_followers: 0.0,
            f_leader: 0.0,
            g_ue: 0.0,
            r0: 0.0,
            vmax: 20.0,
            ue_speed: 10.0,
        };
        let t = theorem2(&g, &inp).unwrap();
        // c = 0: G + Gᵀ = [[0, I], [I, 0]] has λ_max = 1.
        assert!((t.lambda_sym_printed - 1.0).abs() < 1e-12 && (t.eta_printed - 1.0).abs() < 1e-12);
        assert_eq!((t.beta_printed, t.beta_proof), (0.5, 0.25));
        assert!(theorem2(&g, &Theorem2Inputs { tau: 0.0, ..inp }).is_err());
        assert!(theorem2(&g, &Theorem2Inputs { ell: 1.5, ..inp }).is_err());
        assert!(theorem2(&g, &Theorem2Inputs { vmax: 0.0, ..inp }).is_err());
        assert!(
            theorem2(
                &g,
                &Theorem2Inputs {
                    ue_speed: -1.0,
                    ..inp
                }
            )
            .is_err()
        );
        // η = 1, τ = 0.02: ℓ_crit = 1 − e^{−0.02} (printed), 1 − e^{−0.01} (derived);
        // R_sat = (20 − 10)·0.02/0.52.
        assert!((t.ell_critical_printed - (1.0 - (-0.02f64).exp())).abs() < 1e-15);
        assert!((t.ell_critical_derived - (1.0 - (-0.01f64).exp())).abs() < 1e-15);
        assert!((t.saturation_free_radius - 0.2 / 0.52).abs() < 1e-15);
        // At ℓ just above the critical gain ρ_max exceeds 1, just below it does not.
        for (crit, printed) in [
            (t.ell_critical_printed, true),
            (t.ell_critical_derived, false),
        ] {
            for (l, above) in [(crit * (1.0 + 1e-6), true), (crit * (1.0 - 1e-6), false)] {
                let u = theorem2(&g, &Theorem2Inputs { ell: l, ..inp }).unwrap();
                let rho = if printed {
                    u.rho_max_printed
                } else {
                    u.rho_max_derived
                };
                assert_eq!(rho > 1.0, above, "ℓ = {l}: ρ_max = {rho}");
            }
        }
        let along = theorem2_along(&t, &[0.0, 0.5, t.ell_critical_derived, 0.012, 0.0]);
        assert_eq!(
            along,
            Theorem2Along {
                acting: 3,
                min_ell: t.ell_critical_derived,
                failing_printed: 2,
                failing_derived: 1
            }
        );
        // A UE faster than the limit leaves no saturation-free radius.
        let fast = theorem2(
            &g,
            &Theorem2Inputs {
                ue_speed: 30.0,
                ..inp
            },
        )
        .unwrap();
        assert_eq!(fast.saturation_free_radius, 0.0);
    }
}
