//! Verification at the optimum, by the analysis: the objective's curve along each variable
//! through the optimum, and its sensitivity (what is lost a fraction away). The Monte Carlo
//! check is the engine's (the `optimize` command runs it on the optimum's scenario).

use crate::{Error, Evaluation, Optimum, Problem, Result, Sense};

/// Most points of one curve (`curve_points`).
pub const MAX_CURVE_POINTS: usize = 1001;

/// One design point of a curve or a sensitivity probe: the point, and its evaluation or the
/// typed reason there is none (a point the network or the analysis refuses is reported as
/// such, never as a number).
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// The design point (the variables' values, in the problem's order).
    pub x: Vec<f64>,
    /// Its evaluation.
    pub outcome: std::result::Result<Evaluation, Error>,
}

/// The objective and constraints along variable `variable`, the others at the optimum.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The index of the variable that moves.
    pub variable: usize,
    /// The samples, in increasing value of the variable (the optimum among them).
    pub samples: Vec<Sample>,
}

/// The objective `fraction` away from the optimum along one variable, on one side.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensitivity {
    /// The index of the variable.
    pub variable: usize,
    /// −1 (below the optimum) or +1 (above).
    pub side: i8,
    /// Whether the probe lies inside the variable's bounds (outside them it is still
    /// evaluated where the network and the analysis accept it).
    pub inside_bounds: bool,
    /// The probe.
    pub sample: Sample,
    /// The objective lost relative to the optimum's, (f* − f)/|f*| for a maximised objective,
    /// (f − f*)/|f*| for a minimised one (positive = worse); `None` where the probe has no
    /// evaluation or f* = 0.
    pub relative_loss: Option<f64>,
}

/// Checks the number of curve points, 2 ..= [`MAX_CURVE_POINTS`] (what [`curves`] accepts).
///
/// # Errors
/// [`Error::Invalid`] outside the range.
pub fn check_curve_points(points: usize) -> Result<()> {
    if (2..=MAX_CURVE_POINTS).contains(&points) {
        Ok(())
    } else {
        Err(Error::invalid(
            "verify curve_points",
            points,
            format!("2 ..= {MAX_CURVE_POINTS}"),
        ))
    }
}

/// Checks a sensitivity fraction, in (0, 0.5] (what [`sensitivity`] accepts).
///
/// # Errors
/// [`Error::Invalid`] outside the range.
pub fn check_fraction(fraction: f64) -> Result<()> {
    if fraction > 0.0 && fraction <= 0.5 {
        Ok(())
    } else {
        Err(Error::invalid(
            "verify sensitivity (fraction)",
            stochgeo::Value(fraction),
            "in (0, 0.5]",
        ))
    }
}

/// The evaluation at `x`: the optimiser's record if it visited `x`, else a new one.
fn sample(problem: &Problem, optimum: &Optimum, x: Vec<f64>) -> Sample {
    let known = optimum
        .evaluations
        .iter()
        .find(|e| e.x.iter().zip(&x).all(|(a, b)| a.to_bits() == b.to_bits()));
    let outcome = match known {
        Some(e) => Ok(e.clone()),
        None => problem.evaluate(&x),
    };
    Sample { x, outcome }
}

/// The curves along each variable through the optimum: `points` values evenly spaced in the
/// variable's coordinate (ends included; log-spaced for a `log` variable) plus the optimum's
/// own value, or every integer of an integer variable's bounds. Each point is evaluated by
/// the problem's analysis (reusing the optimiser's evaluations where it visited the point).
///
/// # Errors
/// [`Error::Invalid`] for `points` outside 2 ..= [`MAX_CURVE_POINTS`]. A point the analysis
/// refuses is a [`Sample`] with its error, not a failure of the whole.
pub fn curves(problem: &Problem, optimum: &Optimum, points: usize) -> Result<Vec<Curve>> {
    check_curve_points(points)?;
    let best = &optimum.best.x;
    let mut out = Vec::new();
    for (i, v) in problem.variables().iter().enumerate() {
        let mut values = if v.parameter().is_integer() {
            v.integers()
        } else {
            (0..points)
                .map(|j| v.at(j as f64 / (points - 1) as f64))
                .collect()
        };
        if !values.contains(&best[i]) {
            values.push(best[i]);
        }
        values.sort_by(f64::total_cmp);
        let samples = values
            .into_iter()
            .map(|xi| {
                let mut x = best.clone();
                x[i] = xi;
                sample(problem, optimum, x)
            })
            .collect();
        out.push(Curve {
            variable: i,
            samples,
        });
    }
    Ok(out)
}

/// The sensitivity at the optimum: for each variable, the design `fraction` below and above
/// the optimum in the parameter's physical linear unit ([`crate::Parameter::neighbours`]:
/// heights, λ and α times 1 ∓ fraction, the transmit power's watts times 1 ∓ fraction,
/// integers ∓ 1), the others at the optimum.
///
/// # Errors
/// [`Error::Invalid`] for a fraction outside (0, 0.5].
pub fn sensitivity(
    problem: &Problem,
    optimum: &Optimum,
    fraction: f64,
) -> Result<Vec<Sensitivity>> {
    check_fraction(fraction)?;
    let best = &optimum.best;
    let sense = problem.objective().sense();
    let mut out = Vec::new();
    for (i, v) in problem.variables().iter().enumerate() {
        let (lo, hi) = v.bounds();
        for (side, xi) in [-1i8, 1]
            .into_iter()
            .zip(v.parameter().neighbours(best.x[i], fraction))
        {
            let mut x = best.x.clone();
            x[i] = xi;
            let sample = sample(problem, optimum, x);
            let relative_loss = match &sample.outcome {
                Ok(e) if best.objective != 0.0 => Some(match sense {
                    Sense::Maximise => (best.objective - e.objective) / best.objective.abs(),
                    Sense::Minimise => (e.objective - best.objective) / best.objective.abs(),
                }),
                _ => None,
            };
            out.push(Sensitivity {
                variable: i,
                side,
                inside_bounds: (lo..=hi).contains(&xi),
                sample,
                relative_loss,
            });
        }
    }
    Ok(out)
}
