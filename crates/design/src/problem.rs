//! A design problem: a base network, the variables that change it, the objective and the
//! constraints, all checked before any work; and its evaluation at a design point.

use crate::objective::db_to_linear;
use crate::{Constraint, Error, Objective, Parameter, Result, Sense, Variable};
use stochgeo::{Analysis, HeightLaw, Network, Noise, Propagation};

/// Most variables of one problem (the box has 2^n corners, each checked at construction).
pub const MAX_VARIABLES: usize = 8;

/// Most constraints of one problem.
pub const MAX_CONSTRAINTS: usize = 16;

/// The margin by which an infeasible point's cost exceeds every feasible cost (see
/// [`Problem::cost`]): larger than any analysis error of a probability (≤ 1e-4), so a coverage
/// a rounding below 0 never ranks a feasible point among the infeasible ones.
const INFEASIBLE_MARGIN: f64 = 1.0;

/// A validated design problem. Construct with [`Problem::new`].
#[derive(Clone, Debug)]
pub struct Problem {
    base: Network,
    analysis: Analysis,
    variables: Vec<Variable>,
    objective: Objective,
    constraints: Vec<Constraint>,
    /// The distinct thresholds (dB) of the objective and the constraints, in order of
    /// appearance: one coverage call per design point evaluates them all.
    thresholds_db: Vec<f64>,
    needs_rate: bool,
}

/// The objective and constraint values at one design point.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The variables' values, in the problem's order (their units).
    pub x: Vec<f64>,
    /// The objective's value (its unit: [`Objective::unit`]).
    pub objective: f64,
    /// Each constraint's value (coverage: probability; rate: nats), in the problem's order.
    pub constraints: Vec<f64>,
    /// The summed shortfall of the constraints ([`Constraint::shortfall`]); 0 when feasible.
    pub violation: f64,
}

impl Evaluation {
    /// Whether every constraint is met.
    pub fn feasible(&self) -> bool {
        self.violation == 0.0
    }
}

impl Problem {
    /// Checks and builds a problem: `base` is the network every variable changes, `analysis`
    /// the route that evaluates it (the exact one for any channel).
    ///
    /// Checks, in order: the objective's and constraints' settings (thresholds within
    /// −50…+60 dB, targets in range; the reliability objective is [`Error::NotYet`]); 1 to
    /// [`MAX_VARIABLES`] variables, none twice, `height` not beside `hmin`/`hmax`, Hmin's
    /// upper bound ≤ Hmax's lower bound; each variable meaningful for the base network (`alpha`
    /// only for the single-state channel, `channel.tx_power_dbm` only with a link budget,
    /// `hmin`/`hmax` only for uniform or fixed heights); the objective's own variable (`lambda`,
    /// `channel.tx_power_dbm`, `height` for the coverage radius). Then, at every corner of the
    /// box, the network builds (so every point inside does: each limit is an interval) and the
    /// analysis accepts it, including the ergodic rate if the objective or a constraint needs
    /// it. Every capability of the routes is monotone in each parameter (k, m, λ, heights), so
    /// the corners decide for the whole box. Nothing is computed.
    ///
    /// # Errors
    /// [`Error::Invalid`], [`Error::NotYet`], [`Error::Model`] (a corner the network refuses),
    /// [`Error::Unsupported`] (a corner the analysis refuses), each naming what and where.
    pub fn new(
        base: Network,
        analysis: Analysis,
        variables: Vec<Variable>,
        objective: Objective,
        constraints: Vec<Constraint>,
    ) -> Result<Self> {
        objective.check()?;
        if constraints.len() > MAX_CONSTRAINTS {
            return Err(Error::invalid(
                "number of constraints",
                constraints.len(),
                format!("at most {MAX_CONSTRAINTS}"),
            ));
        }
        for (i, c) in constraints.iter().enumerate() {
            c.check(i)?;
        }
        check_variables(&base, &variables)?;
        check_objective(&base, &variables, &objective, &constraints)?;
        let mut thresholds_db = Vec::new();
        let theta = match objective {
            Objective::Coverage { threshold_db } => Some(threshold_db),
            _ => None,
        };
        let constraint_thetas = constraints.iter().filter_map(|c| match c {
            Constraint::Coverage { threshold_db, .. } => Some(*threshold_db),
            Constraint::Rate { .. } => None,
        });
        for t in theta.into_iter().chain(constraint_thetas) {
            if !thresholds_db.contains(&t) {
                thresholds_db.push(t);
            }
        }
        let needs_rate = matches!(
            objective,
            Objective::Rate | Objective::AreaSpectralEfficiency
        ) || constraints
            .iter()
            .any(|c| matches!(c, Constraint::Rate { .. }));
        let p = Self {
            base,
            analysis,
            variables,
            objective,
            constraints,
            thresholds_db,
            needs_rate,
        };
        p.check_corners()?;
        Ok(p)
    }

    /// The base network.
    pub fn base(&self) -> &Network {
        &self.base
    }
    /// The analysis route.
    pub fn analysis(&self) -> Analysis {
        self.analysis
    }
    /// The variables, in order.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }
    /// The objective.
    pub fn objective(&self) -> &Objective {
        &self.objective
    }
    /// The constraints, in order.
    pub fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }
    /// The distinct coverage thresholds (dB) that one evaluation computes.
    pub fn thresholds_db(&self) -> &[f64] {
        &self.thresholds_db
    }

    /// The design point as text for messages: `height = 120 m, lambda = 16 per km²`.
    pub fn describe(&self, x: &[f64]) -> String {
        self.variables
            .iter()
            .zip(x)
            .map(|(v, &x)| v.parameter().show(x))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The network at design point `x` (the variables' values in order, their units): the base
    /// network's builder with each variable set — `height` as a fixed height law, `hmin` /
    /// `hmax` as U(Hmin, Hmax) (a fixed height where they meet), λ per km², the link budget's
    /// transmit power with its other terms kept, k, antennas.
    ///
    /// # Errors
    /// [`Error::Invalid`] for a point of the wrong length; [`Error::Model`] if the builder
    /// refuses it (outside the bounds checked at construction).
    pub fn network_at(&self, x: &[f64]) -> Result<Network> {
        if x.len() != self.variables.len() {
            return Err(Error::invalid(
                "design point length",
                x.len(),
                format!("{} (one value per variable)", self.variables.len()),
            ));
        }
        let model = |source| Error::Model {
            at: self.describe(x),
            source,
        };
        let mut b = self.base.to_builder();
        let (mut hmin, mut hmax) = self.base.heights().range();
        let (mut fixed, mut uniform) = (None, false);
        let mut channel = self.base.channel().clone();
        for (v, &x) in self.variables.iter().zip(x) {
            match v.parameter() {
                Parameter::Height => fixed = Some(x),
                Parameter::Hmin => (hmin, uniform) = (x, true),
                Parameter::Hmax => (hmax, uniform) = (x, true),
                Parameter::Lambda => b = b.density_per_km2(x),
                Parameter::Alpha => b = b.alpha(x),
                Parameter::TxPowerDbm => {
                    let n = channel.noise().ok_or_else(no_budget)?;
                    let noise =
                        Noise::new(x, n.frequency_hz(), n.bandwidth_hz(), n.noise_figure_db())
                            .map_err(model)?;
                    channel = channel.with_noise(noise);
                }
                Parameter::K => b = b.k(x as usize),
                Parameter::Antennas => channel = channel.with_antennas(x as usize),
            }
        }
        if let Some(h) = fixed {
            b = b.heights(HeightLaw::Fixed(h));
        } else if uniform {
            // As a scenario's hmin/hmax: equal ends are a fixed height.
            b = b.heights(if hmin == hmax {
                HeightLaw::Fixed(hmin)
            } else {
                HeightLaw::Uniform {
                    min: hmin,
                    max: hmax,
                }
            });
        }
        b.channel(channel).build().map_err(model)
    }

    /// The objective and constraints at design point `x`: one evaluator of the problem's
    /// analysis, one coverage call at all thresholds, the ergodic rate if needed; the coverage
    /// radius from the channel's mean path loss. Accuracy: the analysis's (exact route: ~5e-6
    /// absolute in coverage, ~1e-5 nats in rate; `docs/model.md`). Deterministic: the same `x`
    /// gives the same bits whatever the thread count of the caller's rayon pool.
    ///
    /// # Errors
    /// [`Error::Model`] (outside the box); [`Error::Evaluation`] where the analysis cannot reach
    /// its accuracy at `x`; [`Error::NonFinite`].
    pub fn evaluate(&self, x: &[f64]) -> Result<Evaluation> {
        let net = self.network_at(x)?;
        let at = || self.describe(x);
        let value_of = |p: Parameter| -> f64 {
            self.variables
                .iter()
                .zip(x)
                .find_map(|(v, &x)| (v.parameter() == p).then_some(x))
                .unwrap_or(f64::NAN)
        };
        let (objective, constraints) =
            if let Objective::CoverageRadius { max_path_loss_db } = self.objective {
                let r = net
                    .channel()
                    .coverage_radius(value_of(Parameter::Height), max_path_loss_db)
                    .map_err(|source| Error::Model { at: at(), source })?;
                (r, Vec::new())
            } else {
                let failed = |source| Error::Evaluation {
                    analysis: self.analysis.name(),
                    at: at(),
                    source,
                };
                let ev = net.evaluator(self.analysis).map_err(failed)?;
                let lin: Vec<f64> = self
                    .thresholds_db
                    .iter()
                    .map(|&t| db_to_linear(t))
                    .collect();
                let cov = if lin.is_empty() {
                    Vec::new()
                } else {
                    ev.coverage(&lin).map_err(failed)?
                };
                let rate = if self.needs_rate {
                    ev.ergodic_rate().map_err(failed)?
                } else {
                    f64::NAN
                };
                let coverage_at = |t: f64| {
                    self.thresholds_db
                        .iter()
                        .position(|&u| u == t)
                        .map_or(f64::NAN, |i| cov[i])
                };
                let objective = match self.objective {
                    Objective::Coverage { threshold_db } => coverage_at(threshold_db),
                    Objective::Rate => rate,
                    Objective::AreaSpectralEfficiency => {
                        net.lambda_per_km2() * rate / std::f64::consts::LN_2
                    }
                    Objective::MinimiseLambda => value_of(Parameter::Lambda),
                    Objective::MinimiseTxPower => value_of(Parameter::TxPowerDbm),
                    Objective::CoverageRadius { .. } | Objective::Reliability { .. } => f64::NAN,
                };
                let constraints = self
                    .constraints
                    .iter()
                    .map(|c| match *c {
                        Constraint::Coverage { threshold_db, .. } => coverage_at(threshold_db),
                        Constraint::Rate { .. } => rate,
                    })
                    .collect();
                (objective, constraints)
            };
        let non_finite = |what: String, value: f64| Error::NonFinite {
            what,
            value,
            at: at(),
        };
        if !objective.is_finite() {
            return Err(non_finite(self.objective.label(), objective));
        }
        let mut violation = 0.0;
        for (c, &v) in self.constraints.iter().zip(&constraints) {
            if !v.is_finite() {
                return Err(non_finite(c.label(), v));
            }
            violation += c.shortfall(v);
        }
        Ok(Evaluation {
            x: x.to_vec(),
            objective,
            constraints,
            violation,
        })
    }

    /// The optimiser's cost of an evaluation (smaller is better), by **feasibility first**
    /// (Deb 2000): a feasible point costs −objective (maximise; objectives ≥ 0, so ≤ 0) or
    /// objective (minimise; ≤ the variable's upper bound); an infeasible point costs that upper
    /// bound on feasible costs plus [`INFEASIBLE_MARGIN`] plus its violation. So every feasible
    /// point beats every infeasible one, and among infeasible points the smaller violation wins;
    /// the objective of an infeasible point does not matter. Nelder–Mead only compares costs,
    /// so this ranking is all it sees; Brent also interpolates them, which the jump at the
    /// constraint's boundary turns into golden-section steps there.
    pub fn cost(&self, e: &Evaluation) -> f64 {
        let sense = self.objective.sense();
        let worst_feasible = match sense {
            Sense::Maximise => 0.0,
            Sense::Minimise => self.objective_upper_bound(),
        };
        if e.feasible() {
            match sense {
                Sense::Maximise => -e.objective,
                Sense::Minimise => e.objective,
            }
        } else {
            worst_feasible + INFEASIBLE_MARGIN + e.violation
        }
    }

    /// The upper bound of a minimised objective: its variable's upper bound.
    fn objective_upper_bound(&self) -> f64 {
        let p = match self.objective {
            Objective::MinimiseTxPower => Parameter::TxPowerDbm,
            _ => Parameter::Lambda,
        };
        self.variables
            .iter()
            .find(|v| v.parameter() == p)
            .map_or(0.0, |v| v.bounds().1)
    }

    /// Every corner of the box builds and is evaluable by the analysis (nothing computed).
    fn check_corners(&self) -> Result<()> {
        let n = self.variables.len();
        for mask in 0..(1usize << n) {
            let x: Vec<f64> = self
                .variables
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    let (lo, hi) = v.bounds();
                    if mask >> i & 1 == 1 { hi } else { lo }
                })
                .collect();
            let net = self.network_at(&x)?;
            let unsupported = |what: String, source| Error::Unsupported {
                analysis: self.analysis.name(),
                what,
                at: self.describe(&x),
                source,
            };
            if let Objective::CoverageRadius { max_path_loss_db } = self.objective {
                let h = x[0];
                net.channel()
                    .coverage_radius(h, max_path_loss_db)
                    .map_err(|source| Error::Model {
                        at: format!("the coverage radius at {}", self.describe(&x)),
                        source,
                    })?;
                continue;
            }
            let what = self.objective.label();
            let ev = net
                .evaluator(self.analysis)
                .map_err(|e| unsupported(what.clone(), e))?;
            if self.needs_rate {
                ev.rate_supported()
                    .map_err(|e| unsupported("the ergodic rate".into(), e))?;
            }
        }
        Ok(())
    }
}

fn no_budget() -> Error {
    Error::invalid(
        "variable channel.tx_power_dbm",
        "a channel without a link budget",
        "a channel with noise (set a link-budget key: tx_power_dbm, frequency_ghz, bandwidth_mhz or noise_figure_db)",
    )
}

/// The variables' own consistency, and their meaning for the base network.
fn check_variables(base: &Network, variables: &[Variable]) -> Result<()> {
    if variables.is_empty() || variables.len() > MAX_VARIABLES {
        return Err(Error::invalid(
            "number of variables",
            variables.len(),
            format!("1 ..= {MAX_VARIABLES}"),
        ));
    }
    let find = |p: Parameter| variables.iter().find(|v| v.parameter() == p);
    for (i, v) in variables.iter().enumerate() {
        if variables[..i]
            .iter()
            .any(|w| w.parameter() == v.parameter())
        {
            return Err(Error::invalid(
                "variable",
                v.parameter(),
                "each parameter at most once",
            ));
        }
    }
    if find(Parameter::Height).is_some()
        && let Some(v) = find(Parameter::Hmin).or(find(Parameter::Hmax))
    {
        return Err(Error::invalid(
            "variable",
            format!("height together with {}", v.parameter()),
            "either height (every UAV at one height) or hmin/hmax, not both",
        ));
    }
    if let (Some(lo), Some(hi)) = (find(Parameter::Hmin), find(Parameter::Hmax))
        && lo.bounds().1 > hi.bounds().0
    {
        return Err(Error::invalid(
            "bounds of hmin and hmax (m)",
            format!(
                "hmin up to {}, hmax from {}",
                stochgeo::Value(lo.bounds().1),
                stochgeo::Value(hi.bounds().0)
            ),
            "hmin's upper bound <= hmax's lower bound (so Hmin <= Hmax everywhere in the box)",
        ));
    }
    if (find(Parameter::Hmin).is_some() || find(Parameter::Hmax).is_some())
        && matches!(base.heights(), HeightLaw::Tabulated(_))
    {
        return Err(Error::invalid(
            "variable hmin/hmax",
            "with tabulated heights",
            "uniform or fixed heights (hmin/hmax set the ends of U(Hmin, Hmax))",
        ));
    }
    if find(Parameter::Alpha).is_some()
        && !matches!(base.channel().propagation(), Propagation::Single)
    {
        return Err(Error::invalid(
            "variable alpha",
            "with a LoS/NLoS channel",
            "the paper's single-state channel (a LoS/NLoS channel's exponents are its states' alpha_los/alpha_nlos)",
        ));
    }
    if find(Parameter::TxPowerDbm).is_some() && base.channel().noise().is_none() {
        return Err(no_budget());
    }
    Ok(())
}

/// The objective's own variable and restrictions.
fn check_objective(
    base: &Network,
    variables: &[Variable],
    objective: &Objective,
    constraints: &[Constraint],
) -> Result<()> {
    let has = |p: Parameter| variables.iter().any(|v| v.parameter() == p);
    let need = |p: Parameter| {
        if has(p) {
            Ok(())
        } else {
            Err(Error::invalid(
                format!("objective '{}'", objective.name()),
                format!("without the variable {p}"),
                format!("a problem with {p} among its variables"),
            ))
        }
    };
    match objective {
        Objective::MinimiseLambda => need(Parameter::Lambda),
        Objective::MinimiseTxPower => need(Parameter::TxPowerDbm),
        Objective::CoverageRadius { .. } => {
            need(Parameter::Height)?;
            if variables.len() != 1 || !constraints.is_empty() {
                return Err(Error::invalid(
                    "objective 'coverage_radius'",
                    format!(
                        "{} variables and {} constraints",
                        variables.len(),
                        constraints.len()
                    ),
                    "the variable height alone, no constraints (a single UAV's link)",
                ));
            }
            if base.channel().noise().is_none()
                || matches!(base.channel().propagation(), Propagation::Single)
            {
                return Err(Error::invalid(
                    "objective 'coverage_radius'",
                    "without a LoS/NLoS channel and a link budget",
                    "a channel with an environment and noise (the carrier frequency sets the free-space loss)",
                ));
            }
            Ok(())
        }
        _ => Ok(()),
    }
}
