//! The argmin drivers: integers by enumeration, one continuous variable by a scan and Brent's
//! method (or golden-section search) inside the scan's best bracket, several by a scan grid and
//! Nelder–Mead in bounded coordinates.

use crate::tracker::{Angles, Line, Point, Progress, Tracker, angle_of, unit_of};
use crate::{Error, Evaluation, Problem, Result};
use argmin::core::{Executor, IterState, KV, Problem as ArgminProblem, Solver, State};
use argmin::core::{TerminationReason, TerminationStatus, observers::ObserverMode};
use argmin::solver::brent::BrentOpt;
use argmin::solver::goldensectionsearch::GoldenSectionSearch;
use argmin::solver::neldermead::NelderMead;
use std::collections::VecDeque;

/// Most combinations of integer values one problem enumerates (each runs the continuous
/// optimiser once).
pub const MAX_INTEGER_POINTS: usize = 256;

/// Most points of one scan grid (all continuous variables together).
pub const MAX_SCAN_POINTS: usize = 1024;

/// Nelder–Mead stops when its best cost has improved by less than this, relative to
/// max(1, |cost|), over the last [`STALL_WINDOW`]·n iterations (n continuous variables): below
/// what the exact analysis resolves (~5e-6 in a probability), so it ends a search that only
/// moves through the analysis's own noise. It also stops when its best point has moved
/// by less than the tolerance in every coordinate over that window.
pub const STALL_TOLERANCE: f64 = 1e-6;

/// Nelder–Mead's stall window, iterations per continuous variable (see [`STALL_TOLERANCE`]).
pub const STALL_WINDOW: u64 = 10;

/// Which argmin solver moves the continuous variables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// Brent for one continuous variable, Nelder–Mead for several.
    #[default]
    Auto,
    /// Brent's method (parabolic steps, golden-section fallback): one variable.
    Brent,
    /// Golden-section search: one variable.
    GoldenSection,
    /// Nelder–Mead: any number of variables.
    NelderMead,
}

impl Method {
    /// `auto`, `brent`, `golden-section`, `nelder-mead`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Brent => "brent",
            Self::GoldenSection => "golden-section",
            Self::NelderMead => "nelder-mead",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        [
            Self::Auto,
            Self::Brent,
            Self::GoldenSection,
            Self::NelderMead,
        ]
        .into_iter()
        .find(|m| m.name() == s)
        .ok_or_else(|| {
            Error::invalid(
                "optimizer method",
                format!("'{s}'"),
                "one of auto, brent, golden-section, nelder-mead",
            )
        })
    }
}

/// How the optimiser runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// The solver.
    pub method: Method,
    /// Scan points per continuous variable, ends included (3 ..= 65); `None`: 9 for one
    /// variable, 5 per variable for two, 3 for more.
    pub scan_points: Option<usize>,
    /// The tolerance in the optimiser's coordinate s ∈ [0, 1] (a fraction of each variable's
    /// range, or of its log-range), in [1e-12, 0.1] [default 1e-3: 0.6 m over 10–600 m]:
    /// Brent's absolute tolerance, the width at which golden-section stops, the move below
    /// which Nelder–Mead counts as stalled.
    pub tolerance: f64,
    /// Most iterations of one solver run (1 ..= 10 000).
    pub max_iterations: u64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            method: Method::Auto,
            scan_points: None,
            tolerance: 1e-3,
            max_iterations: 200,
        }
    }
}

/// What [`Options::setup`] decides for a problem.
struct Setup {
    /// The indices of the integer variables.
    integers: Vec<usize>,
    /// The solver (`None`: integers only, enumerated).
    method: Option<Method>,
    /// Scan points per continuous variable.
    scan: usize,
    /// Every combination of the integer variables' values.
    combos: Vec<Vec<f64>>,
}

impl Options {
    /// Checks these options for `problem` without evaluating anything: the ranges of each
    /// option, the method against the number of continuous variables, the scan grid's size
    /// (≤ [`MAX_SCAN_POINTS`]) and the integer combinations (≤ [`MAX_INTEGER_POINTS`]).
    /// [`optimize`] runs the same checks first.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the option, its value and the valid range.
    pub fn validate(&self, problem: &Problem) -> Result<()> {
        self.setup(problem).map(|_| ())
    }

    fn setup(&self, problem: &Problem) -> Result<Setup> {
        self.check()?;
        let vars = problem.variables();
        let integers: Vec<usize> = (0..vars.len())
            .filter(|&i| vars[i].parameter().is_integer())
            .collect();
        let continuous = vars.len() - integers.len();
        let method = resolve_method(self.method, continuous)?;
        let scan = self.scan_points.unwrap_or(match continuous {
            0 | 1 => 9,
            2 => 5,
            _ => 3,
        });
        if continuous > 0
            && scan
                .checked_pow(continuous as u32)
                .is_none_or(|n| n > MAX_SCAN_POINTS)
        {
            return Err(Error::invalid(
                "optimizer scan_points",
                format!("{scan} per variable for {continuous} continuous variables"),
                format!("at most {MAX_SCAN_POINTS} scan points in all"),
            ));
        }
        let combos = integer_combinations(problem, &integers)?;
        Ok(Setup {
            integers,
            method,
            scan,
            combos,
        })
    }

    fn check(&self) -> Result<()> {
        if let Some(n) = self.scan_points
            && !(3..=65).contains(&n)
        {
            return Err(Error::invalid("optimizer scan_points", n, "3 ..= 65"));
        }
        if !(1e-12..=0.1).contains(&self.tolerance) {
            return Err(Error::invalid(
                "optimizer tolerance (fraction of each variable's range)",
                stochgeo::Value(self.tolerance),
                "in [1e-12, 0.1]",
            ));
        }
        if !(1..=10_000).contains(&self.max_iterations) {
            return Err(Error::invalid(
                "optimizer max_iterations",
                self.max_iterations,
                "1 ..= 10000",
            ));
        }
        Ok(())
    }
}

/// The outcome of an optimisation.
#[derive(Clone, Debug, PartialEq)]
pub struct Optimum {
    /// The best design point: the smallest cost ([`Problem::cost`]) among all evaluations, the
    /// first in evaluation order on ties. If no evaluated point is feasible, the one with the
    /// least violation: the best value reached.
    pub best: Evaluation,
    /// Every evaluation, in order (the optimiser's path, scans included).
    pub evaluations: Vec<Evaluation>,
    /// The solver actually used: `brent`, `golden-section`, `nelder-mead`, or `enumeration`
    /// (integer variables only).
    pub method: &'static str,
    /// Solver iterations, summed over the integer combinations.
    pub iterations: u64,
    /// Why each solver run stopped (argmin's termination reasons, one per run).
    pub terminations: Vec<String>,
}

impl Optimum {
    /// Whether the best point meets every constraint (false: the problem is infeasible inside
    /// its bounds, as far as the search saw, and [`Self::best`] is the least violation).
    pub fn feasible(&self) -> bool {
        self.best.feasible()
    }
}

/// Solves `problem`: every combination of the integer variables is enumerated (at most
/// [`MAX_INTEGER_POINTS`]); for each, the continuous variables are optimised:
///
/// * one variable: a scan of `scan_points` values (ends included, evenly spaced in the
///   variable's coordinate), then Brent's method (argmin `BrentOpt`, absolute tolerance
///   `tolerance` in s) or golden-section search on the bracket of the scan's best point and
///   its two neighbours — a bracket inside the bounds, so nothing outside them is evaluated;
/// * several: a grid of `scan_points` per variable, then Nelder–Mead (argmin `NelderMead`)
///   from the grid's best point with a first simplex of one grid step per variable, in the
///   coordinates s = (1 + sin u)/2, so every vertex is inside the box; it stops when its best
///   cost stalls ([`STALL_TOLERANCE`]) or its best point stops moving by `tolerance` over
///   [`STALL_WINDOW`]·n iterations, its costs' spread is below 1e-12, or at
///   `max_iterations`.
///
/// Constraints are handled by feasibility-first ranking ([`Problem::cost`]). The answer is the
/// best of all evaluations. The scan is what finds the right basin: a second optimum narrower
/// than a scan step can be missed. Deterministic: the same problem and options give the same
/// evaluations in the same order, bit for bit.
///
/// # Errors
/// [`Error::Invalid`] for bad options or too many combinations; the first evaluation's error
/// ([`Error::Evaluation`], …) if the analysis fails at a point; [`Error::Solver`] from argmin.
pub fn optimize(
    problem: &Problem,
    options: &Options,
    progress: Option<Progress>,
) -> Result<Optimum> {
    let Setup {
        integers,
        method,
        scan,
        combos,
    } = options.setup(problem)?;
    let vars = problem.variables();
    let tracker = Tracker::new(problem, progress);
    let mut iterations = 0;
    let mut terminations = Vec::new();
    for (c, combo) in combos.iter().enumerate() {
        let fixed: Vec<(usize, f64)> = integers
            .iter()
            .copied()
            .zip(combo.iter().copied())
            .collect();
        tracker.fix(&fixed);
        if combos.len() > 1 {
            let at: Vec<String> = fixed
                .iter()
                .map(|&(i, x)| vars[i].parameter().show(x))
                .collect();
            tracker.say(&format!(
                "integer combination {}/{}: {}",
                c + 1,
                combos.len(),
                at.join(", ")
            ));
        }
        let run = match method {
            None => {
                tracker.cost_at(&[])?;
                None
            }
            Some(Method::NelderMead) => Some(nelder_mead(&tracker, scan, options)?),
            Some(m) => Some(line(&tracker, m, scan, options)?),
        };
        if let Some((iters, reason)) = run {
            iterations += iters;
            terminations.push(reason);
        }
    }
    let records = tracker.into_records();
    let best = records
        .iter()
        .enumerate()
        .min_by(|(i, a), (j, b)| a.1.total_cmp(&b.1).then(i.cmp(j)))
        .map(|(_, (e, _))| e.clone())
        .ok_or_else(|| Error::Solver {
            solver: "driver".into(),
            message: "no design point was evaluated".into(),
        })?;
    Ok(Optimum {
        best,
        evaluations: records.into_iter().map(|(e, _)| e).collect(),
        method: method.map_or("enumeration", Method::name),
        iterations,
        terminations,
    })
}

/// The solver for `continuous` moving variables (`None`: nothing moves, enumerate only).
fn resolve_method(m: Method, continuous: usize) -> Result<Option<Method>> {
    match (m, continuous) {
        (_, 0) => Ok(None),
        (Method::Auto, 1) => Ok(Some(Method::Brent)),
        (Method::Auto, _) => Ok(Some(Method::NelderMead)),
        (Method::Brent | Method::GoldenSection, n) if n > 1 => Err(Error::invalid(
            "optimizer method",
            format!("{} with {n} continuous variables", m.name()),
            "nelder-mead (or auto) for more than one continuous variable",
        )),
        (m, _) => Ok(Some(m)),
    }
}

/// Every combination of the integer variables' values, the first variable varying slowest.
fn integer_combinations(problem: &Problem, integers: &[usize]) -> Result<Vec<Vec<f64>>> {
    let mut combos: Vec<Vec<f64>> = vec![Vec::new()];
    for &i in integers {
        let values = problem.variables()[i].integers();
        if combos.len().saturating_mul(values.len()) > MAX_INTEGER_POINTS {
            return Err(Error::invalid(
                "integer variables",
                format!("more than {MAX_INTEGER_POINTS} combinations of values"),
                format!("at most {MAX_INTEGER_POINTS} (narrow the bounds of k / antennas)"),
            ));
        }
        combos = combos
            .into_iter()
            .flat_map(|c| {
                values.iter().map(move |&v| {
                    let mut c = c.clone();
                    c.push(v);
                    c
                })
            })
            .collect();
    }
    Ok(combos)
}

/// The scan's coordinates: `n` values from 0 to 1, ends exact.
fn scan_coordinates(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            if i + 1 == n {
                1.0
            } else {
                i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// Runs an argmin executor and turns its failure into the evaluation's typed error.
fn run<O, S, P>(
    tracker: &Tracker<'_>,
    problem: O,
    solver: S,
    name: &str,
    configure: impl FnOnce(IterState<P, (), (), (), (), f64>) -> IterState<P, (), (), (), (), f64>,
) -> Result<(u64, String)>
where
    S: Solver<O, IterState<P, (), (), (), (), f64>>,
    P: Clone,
{
    let mut exec = Executor::new(problem, solver).configure(configure);
    if let Some(obs) = tracker.observer(name) {
        exec = exec.add_observer(obs, ObserverMode::Always);
    }
    match exec.run() {
        Ok(r) => {
            let reason = r
                .state
                .get_termination_reason()
                .map_or_else(|| "not terminated".to_string(), ToString::to_string);
            Ok((r.state.get_iter(), reason))
        }
        Err(e) => Err(tracker.take_error().unwrap_or_else(|| Error::Solver {
            solver: name.into(),
            message: e.to_string(),
        })),
    }
}

/// One continuous variable: scan, then Brent or golden-section in the best bracket.
fn line(tracker: &Tracker<'_>, method: Method, scan: usize, o: &Options) -> Result<(u64, String)> {
    let s = scan_coordinates(scan);
    let mut best = (0, f64::INFINITY);
    for (i, &si) in s.iter().enumerate() {
        let c = tracker.cost_at(&[si])?;
        if c < best.1 {
            best = (i, c);
        }
    }
    let (a, b) = (s[best.0.saturating_sub(1)], s[(best.0 + 1).min(scan - 1)]);
    tracker.say(&format!(
        "scan: {scan} points, best at s = {}; {} on [{}, {}] (s: the variable's coordinate in [0, 1])",
        s[best.0],
        method.name(),
        a,
        b
    ));
    if method == Method::GoldenSection {
        // On 1 + s: argmin's golden-section tolerance is relative to |x|, here ≈ 1..2, so
        // `tolerance / 2` is an absolute width of `tolerance`…2·`tolerance` in s.
        let solver = GoldenSectionSearch::new(1.0 + a, 1.0 + b)
            .and_then(|g| g.with_tolerance(o.tolerance / 2.0))
            .map_err(|e| solver_error("golden-section", &e))?;
        // The bracket's middle (the scan's best, or between the bound and its neighbour):
        // argmin's golden-section degenerates from a start on the bracket's end.
        let start = 1.0 + 0.5 * (a + b);
        let cost = Line {
            tracker,
            offset: 1.0,
        };
        return run(tracker, cost, solver, "golden-section", |st| {
            st.param(start).max_iters(o.max_iterations)
        });
    }
    // Brent: tol = eps·|x| + t with t = `tolerance` absolute in s and eps at the double's
    // square root (its default).
    let solver = BrentOpt::new(a, b).set_tolerance(f64::EPSILON.sqrt(), o.tolerance);
    let cost = Line {
        tracker,
        offset: 0.0,
    };
    run(tracker, cost, solver, "brent", |st| {
        st.max_iters(o.max_iterations)
    })
}

fn solver_error(name: &str, e: &argmin::core::Error) -> Error {
    Error::Solver {
        solver: name.into(),
        message: e.to_string(),
    }
}

/// Several continuous variables: a grid, then Nelder–Mead from its best point.
fn nelder_mead(tracker: &Tracker<'_>, scan: usize, o: &Options) -> Result<(u64, String)> {
    let n = tracker.moving().len();
    let axis = scan_coordinates(scan);
    let mut best: (Vec<f64>, f64) = (Vec::new(), f64::INFINITY);
    let total = scan.pow(n as u32);
    for flat in 0..total {
        let mut rest = flat;
        let mut s = vec![0.0; n];
        for d in (0..n).rev() {
            s[d] = axis[rest % scan];
            rest /= scan;
        }
        let c = tracker.cost_at(&s)?;
        if c < best.1 {
            best = (s, c);
        }
    }
    let step = 1.0 / (scan - 1) as f64;
    let mut simplex = vec![best.0.clone()];
    for d in 0..n {
        let mut v = best.0.clone();
        v[d] = if v[d] + step <= 1.0 {
            v[d] + step
        } else {
            v[d] - step
        };
        simplex.push(v);
    }
    tracker.say(&format!(
        "scan: {total} grid points, best at s = {:?}; nelder-mead from there",
        best.0
    ));
    // The first simplex's costs are computed here, where a failure is a typed error (argmin's
    // Nelder–Mead unwraps them in its init); it then finds them recorded.
    for v in &simplex {
        tracker.cost_at(v)?;
    }
    let vertices: Vec<Point> = simplex
        .iter()
        .map(|v| Point(v.iter().map(|&s| angle_of(s)).collect()))
        .collect();
    let nm = NelderMead::new(vertices)
        .with_sd_tolerance(1e-12)
        .map_err(|e| solver_error("nelder-mead", &e))?;
    let solver = Stall {
        inner: nm,
        window: STALL_WINDOW * n as u64,
        tolerance: o.tolerance,
        history: VecDeque::new(),
    };
    run(tracker, Angles { tracker }, solver, "nelder-mead", |st| {
        st.max_iters(o.max_iterations)
    })
}

/// Nelder–Mead with a stall test: argmin's own test looks at the spread of the simplex's
/// costs only, which the analysis's noise keeps above any useful threshold. It stops when, over
/// the last `window` iterations, either the best cost improved by less than
/// [`STALL_TOLERANCE`]·max(1, |cost|) or the best point moved by less than `tolerance` in every
/// coordinate s (the tolerance the one-variable solvers meet).
struct Stall<S> {
    inner: S,
    window: u64,
    tolerance: f64,
    /// (best cost, best point's coordinates s) of the last `window` + 1 iterations.
    history: VecDeque<(f64, Vec<f64>)>,
}

impl<O, S> Solver<O, IterState<Point, (), (), (), (), f64>> for Stall<S>
where
    S: Solver<O, IterState<Point, (), (), (), (), f64>>,
{
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn init(
        &mut self,
        problem: &mut ArgminProblem<O>,
        state: IterState<Point, (), (), (), (), f64>,
    ) -> std::result::Result<(IterState<Point, (), (), (), (), f64>, Option<KV>), argmin::core::Error>
    {
        self.inner.init(problem, state)
    }

    fn next_iter(
        &mut self,
        problem: &mut ArgminProblem<O>,
        state: IterState<Point, (), (), (), (), f64>,
    ) -> std::result::Result<(IterState<Point, (), (), (), (), f64>, Option<KV>), argmin::core::Error>
    {
        self.inner.next_iter(problem, state)
    }

    fn terminate(&mut self, state: &IterState<Point, (), (), (), (), f64>) -> TerminationStatus {
        let status = self.inner.terminate(state);
        if status.terminated() {
            return status;
        }
        let c = state.get_best_cost();
        let s: Vec<f64> = state
            .get_best_param()
            .map(|p| p.0.iter().map(|&u| unit_of(u)).collect())
            .unwrap_or_default();
        self.history.push_back((c, s));
        if self.history.len() as u64 > self.window {
            let (old_c, old_s) = self.history.pop_front().unwrap_or_default();
            let (_, new_s) = &self.history[self.history.len() - 1];
            let still = old_s.len() == new_s.len()
                && old_s
                    .iter()
                    .zip(new_s)
                    .all(|(a, b)| (a - b).abs() < self.tolerance);
            if still || old_c - c < STALL_TOLERANCE * c.abs().max(1.0) {
                return TerminationStatus::Terminated(TerminationReason::SolverConverged);
            }
        }
        TerminationStatus::NotTerminated
    }
}
