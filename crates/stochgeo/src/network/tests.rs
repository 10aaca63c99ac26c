//! Unit tests of `network` (a sibling file: the module itself holds no test code).

use super::*;

/// P(N ≤ n) for N ~ Poisson(μ) equals Q(n + 1, μ), the regularized upper incomplete gamma
/// (an independent route through statrs), over small and large means.
#[test]
fn at_most_probability_is_the_poisson_cdf() {
    for (density_per_km2, radius) in [(0.01, 3000.0), (0.1, 3000.0), (16.0, 3000.0), (1.0, 500.0)] {
        let net = Network::builder()
            .density_per_km2(density_per_km2)
            .disk(radius)
            .build()
            .unwrap();
        for n in [0_usize, 1, 4, 8, 16] {
            let got = net.at_most_probability(n);
            let want = crate::numerics::gamma_q(n as f64 + 1.0, net.mean_count());
            assert!(
                (got - want).abs() <= 1e-12 * want.max(1e-300) + 1e-300,
                "λ = {density_per_km2}/km², n = {n}: {got} vs {want}"
            );
        }
    }
    let plane = Network::builder().region(Region::Plane).build().unwrap();
    assert_eq!(plane.at_most_probability(4), 0.0);
}

fn invalid_name(r: Result<Network>) -> (&'static str, f64) {
    match r {
        Err(Error::InvalidParameter { name, value, .. }) => (name, value),
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

/// Every parameter has an upper bound, and the error blames the parameter
/// that is out of range (main accepted α = 1e308 and blamed the radius for λ = 1e308).
#[test]
fn out_of_range_parameters_are_refused_by_name() {
    let b = Network::builder;
    let cases: [(Result<Network>, &str, f64); 12] = [
        (b().alpha(1e308).build(), "path-loss exponent α", 1e308),
        (b().alpha(10.5).build(), "path-loss exponent α", 10.5),
        (
            b().region(Region::Plane).alpha(11.0).build(),
            "path-loss exponent α (infinite plane)",
            11.0,
        ),
        (
            b().density_per_km2(1e308).build(),
            "density λ (per m²)",
            1e308 * 1e-6,
        ),
        (
            b().density_per_km2(1e6).build(),
            "density λ (per m²)",
            1e6 * 1e-6,
        ),
        (
            b().density_per_m2(1e-13).build(),
            "density λ (per m²)",
            1e-13,
        ),
        (b().nakagami(1e308, 1.0).build(), "Nakagami m", 1e308),
        (b().nakagami(2.0, 1e7).build(), "Nakagami spread Ω", 1e7),
        (
            b().heights(HeightLaw::Uniform {
                min: 50.0,
                max: 1e300,
            })
            .build(),
            "Hmax (m)",
            1e300,
        ),
        (
            b().heights(HeightLaw::Fixed(2e5)).build(),
            "fixed height (m)",
            2e5,
        ),
        (b().disk(1e300).build(), "disk radius R (m)", 1e300),
        (b().k(1001).build(), "CoMP set size k", 1001.0),
    ];
    for (r, want, value) in cases {
        let (name, got) = invalid_name(r);
        assert_eq!((name, got), (want, value));
    }
    // The message names parameter, value and range.
    let msg = b().density_per_km2(1e308).build().unwrap_err().to_string();
    assert!(
        msg.contains("density λ") && msg.contains("= 1e302:") && msg.contains("1e-2"),
        "{msg}"
    );
    // The bounds themselves are valid: λπR² stays finite at the extreme corner.
    let corner = b()
        .density_per_m2(limits::DENSITY_MAX_PER_M2)
        .disk(limits::RADIUS_MAX_M)
        .alpha(limits::ALPHA_MAX)
        .nakagami(limits::NAKAGAMI_M_MAX, limits::OMEGA_MAX)
        .k(limits::K_MAX)
        .heights(HeightLaw::Fixed(limits::HEIGHT_MAX_M))
        .build()
        .unwrap();
    assert!(corner.mean_count().is_finite() && corner.mean_count() < 3.2e10);
}

/// Deserialisation goes through the builder's checks (main accepted a
/// JSON network with m = 0.1 and an empty tabulated height law), and round-trips.
#[test]
fn deserialisation_validates_and_round_trips() {
    let net = Network::builder()
        .heights(HeightLaw::tabulated(vec![50.0, 120.0, 300.0], vec![1.0, 3.0, 0.5]).unwrap())
        .build()
        .unwrap();
    let json = serde_json::to_string(&net).unwrap();
    let back: Network = serde_json::from_str(&json).unwrap();
    assert_eq!(back, net);
    let bad_m = json.replace("\"m\":2.0", "\"m\":0.1");
    assert_ne!(bad_m, json);
    let err = serde_json::from_str::<Network>(&bad_m)
        .unwrap_err()
        .to_string();
    assert!(err.contains("Nakagami m") && err.contains("0.1"), "{err}");
    let bad_k = json.replace("\"k\":4", "\"k\":0");
    assert_ne!(bad_k, json);
    assert!(serde_json::from_str::<Network>(&bad_k).is_err());
    for law in [
        r#"{"Tabulated":{"heights":[],"density":[]}}"#,
        r#"{"Tabulated":{"heights":[50.0,100.0],"density":[1.0]}}"#,
        r#"{"Tabulated":{"heights":[100.0,50.0],"density":[1.0,1.0]}}"#,
        r#"{"Tabulated":{"heights":[50.0,100.0],"density":[0.0,0.0]}}"#,
        r#"{"Uniform":{"min":300.0,"max":50.0}}"#,
        r#"{"Uniform":{"min":-1.0,"max":50.0}}"#,
        r#"{"Fixed":1e300}"#,
    ] {
        assert!(serde_json::from_str::<HeightLaw>(law).is_err(), "{law}");
    }
    let ok: HeightLaw = serde_json::from_str(r#"{"Uniform":{"min":50.0,"max":300.0}}"#).unwrap();
    assert_eq!(ok, HeightLaw::default());
}

/// The tabulated law's quantile inverts its CDF: one panel with density 1 → 3 on [0, 1] m
/// has F(t) = (t + t²)/2, so the quantile of v is (√(1 + 8v) − 1)/2 (closed form).
#[test]
fn tabulated_quantile_is_the_closed_form_inverse() {
    let t = TabulatedHeights::new(vec![0.0, 1.0], vec![1.0, 3.0]).unwrap();
    for v in [0.0_f64, 1e-9, 0.1, 0.37, 0.5, 0.9, 1.0 - 1e-12] {
        let want = ((1.0 + 8.0 * v).sqrt() - 1.0) / 2.0;
        assert!((t.quantile(0.3, v) - want).abs() < 1e-15, "v = {v}");
    }
    // A flat panel (d0 = d1) is uniform.
    let flat = TabulatedHeights::new(vec![10.0, 20.0], vec![2.0, 2.0]).unwrap();
    assert!((flat.quantile(0.5, 0.25) - 12.5).abs() < 1e-12);
    // pdf integrates to 1 over the quadrature nodes.
    let law = HeightLaw::Tabulated(t);
    let total: f64 = law.nodes().iter().map(|n| n.1).sum();
    assert!((total - 1.0).abs() < 1e-14);
    assert!((law.pdf(0.5) - 1.0).abs() < 1e-15);
}
