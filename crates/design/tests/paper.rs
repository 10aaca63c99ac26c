//! The drivers at the paper's channel (a fast exact route): one-variable answers against dense
//! grids over randomized scenarios, integers by enumeration, infeasible constraints, typed
//! errors before any work, determinism across thread counts, curves and sensitivity.

mod common;

use common::{Mix, assert_matches_grid, grid_1d};
use stochgeo::{Analysis, Channel, Environment, HeightLaw, Network, Noise};
use uavcomp_design::{
    Constraint, Error, Method, Objective, Options, Parameter, Problem, Variable, curves, optimize,
    sensitivity,
};

fn var(p: Parameter, lo: f64, hi: f64) -> Variable {
    Variable::new(p, lo, hi, false).unwrap()
}

fn coverage(t: f64) -> Objective {
    Objective::Coverage { threshold_db: t }
}

/// Randomized one-variable problems over the paper's model (non-integer and small m, α near 2
/// and large, k up to 3, thresholds −10…10 dB, a variable among height, λ (log), α, hmax;
/// then two extreme cases: k = 8 with m = 0.55 at +35 dB, k = 12 at −40 dB):
/// the optimiser's answer equals a 41-point grid's to the grid's resolution, by Brent and by
/// golden-section search. At the paper's channel these objectives are monotone, so the optima
/// sit on a bound (the interior optima of the LoS/NLoS channels are in `environments.rs`).
#[test]
fn one_variable_answers_match_dense_grids() {
    let mut rng = Mix(29);
    for case in 0..6 {
        let (k, m, t) = match case {
            4 => (8, 0.55, 35.0),
            5 => (12, rng.uniform(0.6, 4.0), -40.0),
            _ => (
                1 + (case % 3),
                rng.uniform(0.6, 4.0),
                rng.uniform(-10.0, 10.0),
            ),
        };
        let alpha = rng.uniform(2.3, 4.5);
        let b = Network::builder()
            .k(k)
            .nakagami(m, 1.0)
            .alpha(alpha)
            .disk(2000.0);
        let (base, v) = match case % 4 {
            0 => (b, var(Parameter::Height, 0.0, 400.0)),
            1 => (
                b.heights(HeightLaw::Fixed(80.0)),
                Variable::new(Parameter::Lambda, 2.0, 200.0, true).unwrap(),
            ),
            2 => (
                b.heights(HeightLaw::Fixed(60.0)),
                var(Parameter::Alpha, 2.1, 5.0),
            ),
            _ => (b, var(Parameter::Hmax, 60.0, 600.0)),
        };
        let p = Problem::new(
            base.build().unwrap(),
            Analysis::Exact,
            vec![v],
            coverage(t),
            vec![],
        )
        .unwrap();
        let g = grid_1d(&p, 0, &[0.0], 41);
        for method in [Method::Brent, Method::GoldenSection] {
            let o = Options {
                method,
                ..Options::default()
            };
            let opt = optimize(&p, &o, None).unwrap();
            let what = format!(
                "case {case} ({}, k = {k}, m = {m:.3}, α = {alpha:.3}, θ = {t:.2} dB, {})",
                v.parameter(),
                method.name()
            );
            assert_matches_grid(&p, &opt, &g, 1e-7, &what);
        }
    }
}

/// k by enumeration beside a continuous height: the answer is the best of the per-k optima,
/// each of which matches its own grid.
#[test]
fn integers_are_enumerated() {
    let base = Network::builder().nakagami(1.5, 1.0).build().unwrap();
    let vars = vec![
        var(Parameter::K, 1.0, 3.0),
        var(Parameter::Height, 5.0, 300.0),
    ];
    let p = Problem::new(base.clone(), Analysis::Exact, vars, coverage(-3.0), vec![]).unwrap();
    let opt = optimize(&p, &Options::default(), None).unwrap();
    assert_eq!(opt.method, "brent");
    assert_eq!(opt.terminations.len(), 3);
    let mut best = (0.0, f64::NEG_INFINITY);
    for k in 1..=3 {
        let pk = Problem::new(
            base.to_builder().k(k).build().unwrap(),
            Analysis::Exact,
            vec![var(Parameter::Height, 5.0, 300.0)],
            coverage(-3.0),
            vec![],
        )
        .unwrap();
        let ok = optimize(&pk, &Options::default(), None).unwrap();
        let g = grid_1d(&pk, 0, &[0.0], 61);
        assert_matches_grid(&pk, &ok, &g, 1e-7, &format!("k = {k}"));
        if ok.best.objective > best.1 {
            best = (k as f64, ok.best.objective);
        }
    }
    assert_eq!(opt.best.x[0], best.0);
    assert!((opt.best.objective - best.1).abs() < 1e-9);
}

/// A target no design in the box meets is an answer: infeasible, with the best value reached —
/// the least shortfall, i.e. the largest coverage at the constraint's threshold, which the
/// unconstrained problem finds too.
#[test]
fn an_unmeetable_constraint_is_reported_infeasible() {
    let base = Network::builder().k(2).build().unwrap();
    let h = var(Parameter::Height, 10.0, 400.0);
    let target = Constraint::Coverage {
        threshold_db: 10.0,
        at_least: 0.99,
    };
    let p = Problem::new(
        base.clone(),
        Analysis::Exact,
        vec![h],
        Objective::Rate,
        vec![target],
    )
    .unwrap();
    let opt = optimize(&p, &Options::default(), None).unwrap();
    assert!(!opt.feasible());
    assert!(opt.evaluations.iter().all(|e| !e.feasible()));
    let free = Problem::new(base, Analysis::Exact, vec![h], coverage(10.0), vec![]).unwrap();
    let g = grid_1d(&free, 0, &[0.0], 81);
    let free_opt = optimize(&free, &Options::default(), None).unwrap();
    assert_matches_grid(&free, &free_opt, &g, 1e-7, "unconstrained");
    let reached = opt.best.constraints[0];
    eprintln!(
        "infeasible: best coverage reached {reached} (target 0.99), unconstrained {}",
        free_opt.best.objective
    );
    assert!((reached - free_opt.best.objective).abs() < 1e-6);
    assert!((opt.best.violation - (0.99 - reached)).abs() < 1e-12);
}

/// A problem's parts and a word its refusal must contain.
type Case = (
    Network,
    Vec<Variable>,
    Objective,
    Vec<Constraint>,
    &'static str,
);

/// Bad input is a typed error naming what is wrong, before any evaluation.
#[test]
fn bad_problems_are_refused_before_any_work() {
    let paper = Network::builder().build().unwrap();
    let urban = Network::builder()
        .channel(Channel::environment(Environment::Urban))
        .build()
        .unwrap();
    let h = var(Parameter::Height, 10.0, 300.0);
    let cases: Vec<Case> = vec![
        (
            paper.clone(),
            vec![],
            coverage(0.0),
            vec![],
            "number of variables",
        ),
        (
            paper.clone(),
            vec![h, h],
            coverage(0.0),
            vec![],
            "at most once",
        ),
        (
            paper.clone(),
            vec![h, var(Parameter::Hmin, 10.0, 50.0)],
            coverage(0.0),
            vec![],
            "height together with hmin",
        ),
        (
            paper.clone(),
            vec![
                var(Parameter::Hmin, 10.0, 200.0),
                var(Parameter::Hmax, 100.0, 300.0),
            ],
            coverage(0.0),
            vec![],
            "hmin's upper bound",
        ),
        (
            paper.clone(),
            vec![var(Parameter::Height, 10.0, 2e5)],
            coverage(0.0),
            vec![],
            "height",
        ),
        (
            paper.clone(),
            vec![var(Parameter::K, 1.0, 20.0)],
            coverage(0.0),
            vec![],
            "k = 20",
        ),
        (
            paper.clone(),
            vec![h],
            coverage(80.0),
            vec![],
            "threshold_db",
        ),
        (
            paper.clone(),
            vec![h],
            Objective::Reliability {
                threshold_db: 0.0,
                reliability: 0.9,
            },
            vec![],
            "not implemented yet",
        ),
        (
            paper.clone(),
            vec![h],
            Objective::MinimiseLambda,
            vec![],
            "without the variable lambda",
        ),
        (
            urban.clone(),
            vec![var(Parameter::Alpha, 2.5, 4.0)],
            coverage(0.0),
            vec![],
            "alpha",
        ),
        (
            paper.clone(),
            vec![var(Parameter::TxPowerDbm, 0.0, 30.0)],
            coverage(0.0),
            vec![],
            "link budget",
        ),
        (
            paper.clone(),
            vec![h],
            Objective::CoverageRadius {
                max_path_loss_db: 110.0,
            },
            vec![],
            "LoS/NLoS channel",
        ),
        (
            paper.clone(),
            vec![h],
            coverage(0.0),
            vec![Constraint::Coverage {
                threshold_db: 0.0,
                at_least: 1.5,
            }],
            "at_least",
        ),
        (
            Network::builder()
                .density_per_km2(1.0)
                .disk(200.0)
                .build()
                .unwrap(),
            vec![h],
            Objective::Rate,
            vec![],
            "ergodic rate",
        ),
    ];
    for (net, vars, obj, cons, want) in cases {
        let e = Problem::new(net, Analysis::Exact, vars, obj, cons)
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "wanted '{want}' in: {e}");
    }
    // A corner the exact route refuses names the analysis and the corner.
    let e = Problem::new(
        paper,
        Analysis::Exact,
        vec![var(Parameter::K, 10.0, 17.0)],
        coverage(0.0),
        vec![],
    )
    .unwrap_err();
    assert!(matches!(e, Error::Unsupported { .. }), "{e}");
    assert!(
        e.to_string().contains("analysis 'exact'") && e.to_string().contains("k = 17"),
        "{e}"
    );
}

/// The same problem gives the same evaluations, bit for bit, on one thread and on two.
#[test]
fn optimisation_is_deterministic_across_threads() {
    let base = Network::builder().k(3).build().unwrap();
    let vars = vec![
        var(Parameter::Height, 20.0, 300.0),
        Variable::new(Parameter::Lambda, 4.0, 64.0, true).unwrap(),
    ];
    let c = Constraint::Coverage {
        threshold_db: -5.0,
        at_least: 0.9,
    };
    let p = Problem::new(
        base,
        Analysis::Exact,
        vars,
        Objective::AreaSpectralEfficiency,
        vec![c],
    )
    .unwrap();
    let o = Options {
        max_iterations: 20,
        ..Options::default()
    };
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| optimize(&p, &o, None).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a, b);
    assert_eq!(a.method, "nelder-mead");
}

/// Curves pass through the optimum and never beat it along a variable (to the tolerance's
/// effect); the sensitivity probes are 10 % away and lose objective at an interior optimum.
#[test]
fn curves_and_sensitivity_around_the_optimum() {
    let base = Network::builder()
        .k(1)
        .channel(Channel::paper())
        .build()
        .unwrap();
    let p = Problem::new(
        base,
        Analysis::Exact,
        vec![Variable::new(Parameter::Lambda, 1.0, 100.0, true).unwrap()],
        coverage(0.0),
        vec![],
    )
    .unwrap();
    let opt = optimize(&p, &Options::default(), None).unwrap();
    let cs = curves(&p, &opt, 21).unwrap();
    assert_eq!(cs.len(), 1);
    assert!(cs[0].samples.iter().any(|s| s.x == opt.best.x));
    for s in &cs[0].samples {
        let e = s.outcome.as_ref().unwrap();
        assert!(
            e.objective <= opt.best.objective + 1e-7,
            "{} > {}",
            e.objective,
            opt.best.objective
        );
    }
    let sens = sensitivity(&p, &opt, 0.1).unwrap();
    assert_eq!(sens.len(), 2);
    for s in &sens {
        let x = s.sample.x[0];
        assert!((x / opt.best.x[0] - 1.0 - 0.1 * f64::from(s.side)).abs() < 1e-12);
        if s.inside_bounds {
            assert!(s.relative_loss.unwrap() >= -1e-7);
        }
    }
    assert!(curves(&p, &opt, 1).is_err() && sensitivity(&p, &opt, 0.0).is_err());
}

/// The transmit power and antennas move the channel's link budget and MRT; the network at a
/// design point is the base's with exactly those keys changed.
#[test]
fn design_points_change_only_their_parameters() {
    let noise = Noise::new(20.0, 2e9, 10e6, 7.0).unwrap();
    let base = Network::builder()
        .k(2)
        .channel(Channel::environment(Environment::Suburban).with_noise(noise))
        .build()
        .unwrap();
    let vars = vec![
        var(Parameter::TxPowerDbm, -10.0, 30.0),
        var(Parameter::Antennas, 1.0, 4.0),
        var(Parameter::Hmin, 10.0, 60.0),
    ];
    let p = Problem::new(base.clone(), Analysis::Exact, vars, coverage(0.0), vec![]).unwrap();
    let net = p.network_at(&[5.0, 3.0, 60.0]).unwrap();
    let want = base
        .to_builder()
        .heights(HeightLaw::Uniform {
            min: 60.0,
            max: 300.0,
        })
        .channel(
            base.channel()
                .clone()
                .with_noise(Noise::new(5.0, 2e9, 10e6, 7.0).unwrap())
                .with_antennas(3),
        )
        .build()
        .unwrap();
    assert_eq!(net, want);
    assert!(p.network_at(&[5.0, 3.0]).is_err());
}
