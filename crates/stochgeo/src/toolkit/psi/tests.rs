//! Unit tests of `toolkit::psi`.

use super::*;
use crate::numerics::euler_inversion;
use num_complex::Complex64;

/// Nodes (jac, p) of a smooth interferer density in ln w with p spanning the explicit terms,
/// the series cut and the expansion.
fn nodes(scale: f64, count: usize) -> Vec<(f64, f64)> {
    (0..count)
        .map(|i| {
            let x = i as f64 / (count - 1) as f64;
            (0.02 + 0.01 * x, scale * 10f64.powf(2.0 - 12.0 * x))
        })
        .collect()
}

/// The law of two per-state tables (m = 2 and m = 1.5, the second 20 dB weaker) against
/// the independent per-s route: Ψ summed from each table's `log_laplace_complex` and the
/// plain Euler inversion, where that inversion has converged; and a one-table law equal
/// to the table's own checked inversion, bit for bit.
#[test]
fn multi_state_law_matches_the_per_s_inversion() {
    let los = InterferenceTable::from_nodes(nodes(1.0, 300), 2.0);
    let nlos = InterferenceTable::from_nodes(nodes(0.01, 300), 1.5);
    let (m0, v0) = los.node_moments();
    // Moments against the nodes directly: E[I] = Σ jac·m·p, Var = Σ jac·m(m+1)p².
    let direct: (f64, f64) = nodes(1.0, 300).iter().fold((0.0, 0.0), |(a, b), &(j, p)| {
        (a + j * 2.0 * p, b + j * 6.0 * p * p)
    });
    assert!((m0 / direct.0 - 1.0).abs() < 1e-13 && (v0 / direct.1 - 1.0).abs() < 1e-13);
    let single = InterferenceLaw::new(vec![InterferenceTable::from_nodes(nodes(1.0, 300), 2.0)]);
    let law = InterferenceLaw::new(vec![los, nlos]);
    let (mean, _) = law.moments();
    let mut compared = 0;
    for r in [0.05, 0.2, 0.5, 1.0, 2.0, 5.0, 20.0] {
        let y = r * mean;
        assert_eq!(
            single.cdf(y).unwrap().to_bits(),
            single.tables[0].cdf(y).unwrap().to_bits()
        );
        let got = law.cdf(y).unwrap();
        let fhat = |s: Complex64| {
            let psi: Complex64 = law.tables.iter().map(|t| t.log_laplace_complex(s)).sum();
            (-psi).exp() / s
        };
        let reference = euler_inversion(fhat, y);
        assert!(
            (got - reference).abs() < 1e-9,
            "F_I({y}) = {got} vs {reference}"
        );
        assert!((0.0..=1.0 + 1e-9).contains(&got));
        compared += 1;
    }
    assert_eq!(compared, 7);
    // The void probability e^{−count} bounds F_I from below.
    assert!(law.cdf(1e-6 * mean).unwrap() >= (-law.count()).exp() - 1e-9);
}
