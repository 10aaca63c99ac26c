//! The bridge between argmin and a [`Problem`]: the cost functions (in the optimiser's
//! coordinates), the record of every evaluation (each design point evaluated once), the
//! typed error of a failed evaluation, and the progress observer.

use crate::{Error, Evaluation, Problem, Result};
use argmin::core::observers::Observe;
use argmin::core::{CostFunction, IterState, KV, State};
use argmin_math::{ArgminAdd, ArgminMul, ArgminSub};
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

/// Where progress lines go (stderr in the command, nowhere in Python): called with one line of
/// text per solver iteration and per stage.
pub type Progress = Arc<dyn Fn(&str) + Send + Sync>;

/// A point of Nelder–Mead's unconstrained space (one coordinate u per continuous variable;
/// s = (1 + sin u)/2 ∈ [0, 1], so no vertex ever leaves the box). argmin's vector arithmetic
/// is implemented here so that argmin needs no `rand` (its `Vec` support pulls rand 0.9).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Point(pub(crate) Vec<f64>);

impl ArgminAdd<Point, Point> for Point {
    fn add(&self, other: &Point) -> Point {
        Point(self.0.iter().zip(&other.0).map(|(a, b)| a + b).collect())
    }
}

impl ArgminSub<Point, Point> for Point {
    fn sub(&self, other: &Point) -> Point {
        Point(self.0.iter().zip(&other.0).map(|(a, b)| a - b).collect())
    }
}

impl ArgminMul<f64, Point> for Point {
    fn mul(&self, other: &f64) -> Point {
        Point(self.0.iter().map(|a| a * other).collect())
    }
}

/// u → s = (1 + sin u)/2: the whole line onto [0, 1], smooth, with the bounds reachable.
pub(crate) fn unit_of(u: f64) -> f64 {
    0.5 * (1.0 + u.sin())
}

/// s → u = asin(2s − 1), the inverse of [`unit_of`] on [−π/2, π/2].
pub(crate) fn angle_of(s: f64) -> f64 {
    (2.0 * s - 1.0).clamp(-1.0, 1.0).asin()
}

/// What the progress observer shows: the evaluations so far and the best one.
#[derive(Default)]
struct Status {
    evaluations: usize,
    best: String,
}

/// Every evaluation of one optimisation, in order, each design point once (keyed by the bits
/// of its values: the drivers revisit points, e.g. the scan's best inside Brent's bracket).
pub(crate) struct Tracker<'p> {
    problem: &'p Problem,
    /// The values of the integer variables for the current sub-problem (by variable index).
    fixed: RefCell<Vec<Option<f64>>>,
    records: RefCell<Vec<(Evaluation, f64)>>,
    index: RefCell<HashMap<Vec<u64>, usize>>,
    /// The first error of an evaluation: argmin only carries text, this keeps the type.
    error: RefCell<Option<Error>>,
    status: Arc<Mutex<Status>>,
    progress: Option<Progress>,
}

impl<'p> Tracker<'p> {
    pub(crate) fn new(problem: &'p Problem, progress: Option<Progress>) -> Self {
        Self {
            problem,
            fixed: RefCell::new(vec![None; problem.variables().len()]),
            records: RefCell::new(Vec::new()),
            index: RefCell::new(HashMap::new()),
            error: RefCell::new(None),
            status: Arc::new(Mutex::new(Status::default())),
            progress,
        }
    }

    /// Fixes the integer variables (by index) for the next sub-problem; the others move.
    pub(crate) fn fix(&self, values: &[(usize, f64)]) {
        let mut f = self.fixed.borrow_mut();
        f.fill(None);
        for &(i, x) in values {
            f[i] = Some(x);
        }
    }

    /// The indices of the variables that move in the current sub-problem.
    pub(crate) fn moving(&self) -> Vec<usize> {
        let f = self.fixed.borrow();
        (0..f.len()).filter(|&i| f[i].is_none()).collect()
    }

    /// The design point of coordinates `s` (one per moving variable, in [0, 1]).
    pub(crate) fn point(&self, s: &[f64]) -> Vec<f64> {
        let f = self.fixed.borrow();
        let mut it = s.iter();
        self.problem
            .variables()
            .iter()
            .zip(f.iter())
            .map(|(v, fixed)| fixed.unwrap_or_else(|| v.at(*it.next().unwrap_or(&0.0))))
            .collect()
    }

    /// The cost at coordinates `s`, evaluating the design point unless it was evaluated.
    pub(crate) fn cost_at(&self, s: &[f64]) -> Result<f64> {
        let x = self.point(s);
        let key: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
        if let Some(&i) = self.index.borrow().get(&key) {
            return Ok(self.records.borrow()[i].1);
        }
        let e = self.problem.evaluate(&x)?;
        let cost = self.problem.cost(&e);
        let mut status = self.status.lock().unwrap_or_else(PoisonError::into_inner);
        status.evaluations += 1;
        let better = self.records.borrow().iter().all(|(_, c)| cost < *c);
        if better {
            status.best = self.describe(&e);
        }
        drop(status);
        let mut records = self.records.borrow_mut();
        self.index.borrow_mut().insert(key, records.len());
        records.push((e, cost));
        Ok(cost)
    }

    /// [`Self::cost_at`] for argmin: a failure is kept (typed) and argmin gets its text.
    fn argmin_cost(&self, s: &[f64]) -> std::result::Result<f64, argmin::core::Error> {
        self.cost_at(s).map_err(|e| {
            let text = e.to_string();
            self.error.borrow_mut().get_or_insert(e);
            argmin::core::Error::msg(text)
        })
    }

    /// The kept evaluation error, if argmin stopped because of one.
    pub(crate) fn take_error(&self) -> Option<Error> {
        self.error.borrow_mut().take()
    }

    /// A progress line.
    pub(crate) fn say(&self, line: &str) {
        if let Some(p) = &self.progress {
            p(line);
        }
    }

    /// An argmin observer that prints the solver's iterations through this tracker's progress.
    pub(crate) fn observer(&self, solver: &str) -> Option<Observer> {
        self.progress.as_ref().map(|p| Observer {
            solver: solver.to_string(),
            status: self.status.clone(),
            progress: p.clone(),
        })
    }

    /// `coverage at 0 dB = 0.91 at height = 105 m (feasible)`.
    fn describe(&self, e: &Evaluation) -> String {
        let o = self.problem.objective();
        let unit = match o.unit() {
            "" => String::new(),
            u => format!(" {u}"),
        };
        format!(
            "{} = {}{unit} at {}{}",
            o.label(),
            stochgeo::Value(e.objective),
            self.problem.describe(&e.x),
            if e.feasible() { "" } else { " (infeasible)" }
        )
    }

    /// The evaluations so far, in order, with their costs.
    pub(crate) fn into_records(self) -> Vec<(Evaluation, f64)> {
        self.records.into_inner()
    }
}

/// Brent's and golden-section's cost: one coordinate s (golden-section runs on 1 + s, so that
/// its relative tolerance is an absolute one in s).
pub(crate) struct Line<'t, 'p> {
    pub(crate) tracker: &'t Tracker<'p>,
    pub(crate) offset: f64,
}

impl CostFunction for Line<'_, '_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, p: &f64) -> std::result::Result<f64, argmin::core::Error> {
        self.tracker.argmin_cost(&[p - self.offset])
    }
}

/// Nelder–Mead's cost: angles u, one per moving variable.
pub(crate) struct Angles<'t, 'p> {
    pub(crate) tracker: &'t Tracker<'p>,
}

impl CostFunction for Angles<'_, '_> {
    type Param = Point;
    type Output = f64;
    fn cost(&self, p: &Point) -> std::result::Result<f64, argmin::core::Error> {
        let s: Vec<f64> = p.0.iter().map(|&u| unit_of(u)).collect();
        self.tracker.argmin_cost(&s)
    }
}

/// Progress through argmin's observer interface: one line per iteration of the solver.
pub(crate) struct Observer {
    solver: String,
    status: Arc<Mutex<Status>>,
    progress: Progress,
}

impl<P: Clone> Observe<IterState<P, (), (), (), (), f64>> for Observer {
    fn observe_iter(
        &mut self,
        state: &IterState<P, (), (), (), (), f64>,
        _kv: &KV,
    ) -> std::result::Result<(), argmin::core::Error> {
        let s = self.status.lock().unwrap_or_else(PoisonError::into_inner);
        (self.progress)(&format!(
            "{} iteration {}: {} evaluations, best {}",
            self.solver,
            state.get_iter() + 1,
            s.evaluations,
            s.best
        ));
        Ok(())
    }
}
