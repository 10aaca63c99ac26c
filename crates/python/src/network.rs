//! `uavcomp.Network`: the model's validated value as a Python object that pickles, compares,
//! hashes and prints as the call that builds it.
//!
//! The keywords are the library's builder; every range check is the library's, except that this
//! edge checks the density in the user's unit (per km²) and the integer k before the builder
//! sees them. The channel is a [`Channel`].

use crate::args::{integer, py_repr, real, real_in, text};
use crate::channel::Channel;
use crate::errors::{invalid, model_error};
use crate::evaluator::Evaluator;
use crate::value::{reduce, value_hash};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyTuple};
use std::sync::Arc;
use uavcomp::stochgeo::limits::{DENSITY_MAX_PER_M2, DENSITY_MIN_PER_M2, K_MAX};
use uavcomp::stochgeo::{self, Analysis, HeightLaw, Network as RsNetwork, Region};
use uavcomp_cli::channel_args::ChannelArgs;

/// Version of the pickled state; a state of another version is refused with a message.
const STATE_VERSION: u32 = 1;

/// A validated UAV network: a marked Poisson point process of UAV base stations on a disk (or
/// the infinite plane) around the typical user, with Nakagami-m fading and CoMP sets of k UAVs.
///
/// Parameters
/// ----------
/// density_per_km2 : float, default 16.0
///     UAV density λ per km², in [1e-06, 10000].
/// alpha : float, default 2.8
///     Path-loss exponent α (dimensionless), in (0, 10] on a disk and (2, 10] on the plane.
/// m : float, default 2.0
///     Nakagami shape m (dimensionless), in [0.5, 100].
/// omega : float, default 1.0
///     Nakagami spread Ω = E|h|² (dimensionless power gain), in [1e-06, 1e+06].
/// k : int, default 4
///     CoMP set size (UAVs serving the user jointly), in [1, 1000].
/// heights : float or (float, float), default (50.0, 300.0)
///     UAV heights in m, each in [0, 1e5]: a pair (Hmin, Hmax) for heights uniform on
///     [Hmin, Hmax], or one float for every UAV at that height.
/// radius_m : float or None, default 3000.0
///     Radius R of the disk in m, in [1, 1e6]; None for the infinite plane (analysis only).
/// channel : Channel, dict or None, default None
///     The air-to-ground channel (a dict is the keywords of :class:`Channel`, as ``to_json``
///     writes them); None is the paper's (one state, SIR, one antenna, nearest).
///
/// Raises
/// ------
/// ValueError
///     A value outside its range; the message names the parameter, the value and the range.
/// TypeError
///     A value of the wrong type: bool, str or complex for a number, a float for ``k``.
///
/// See Also
/// --------
/// Network.evaluator : the analysis of this network.
/// simulate : its Monte Carlo simulation.
///
/// Examples
/// --------
/// >>> import uavcomp
/// >>> net = uavcomp.Network(density_per_km2=16, alpha=2.8, k=2)
/// >>> net
/// uavcomp.Network(density_per_km2=16.0, alpha=2.8, m=2.0, omega=1.0, k=2, heights=(50.0, 300.0), radius_m=3000.0)
/// >>> net == eval(repr(net))
/// True
#[pyclass(module = "uavcomp")]
#[derive(Clone)]
pub(crate) struct Network {
    pub(crate) inner: RsNetwork,
    /// λ as given (per km²): the builder keeps λ per m², whose product with 1e6 need not read
    /// back to the typed number.
    density_per_km2: f64,
    /// The channel as given; None for the paper's.
    channel: Option<Channel>,
}

fn heights_from_py(h: &Bound<'_, PyAny>) -> PyResult<HeightLaw> {
    const WANT: &str = "a float (one height, m) or a pair (Hmin, Hmax) in m";
    if let Ok(seq) = h
        .cast::<PyTuple>()
        .map(|t| t.as_any().clone())
        .or_else(|_| h.cast::<pyo3::types::PyList>().map(|l| l.as_any().clone()))
    {
        if seq.len()? != 2 {
            return Err(invalid("heights", seq.repr()?, WANT));
        }
        let lo = real("heights[0] (Hmin, m)", &seq.get_item(0)?)?;
        let hi = real("heights[1] (Hmax, m)", &seq.get_item(1)?)?;
        return Ok(if lo == hi {
            HeightLaw::Fixed(lo)
        } else {
            HeightLaw::Uniform { min: lo, max: hi }
        });
    }
    real("heights", h)
        .map(HeightLaw::Fixed)
        .map_err(|_| crate::errors::wrong_type("heights", WANT, h))
}

fn default_network() -> &'static RsNetwork {
    static NET: std::sync::OnceLock<RsNetwork> = std::sync::OnceLock::new();
    NET.get_or_init(|| {
        RsNetwork::builder()
            .build()
            .expect("the builder's defaults are valid")
    })
}

/// The `radius_m` keyword: omitted (the default disk) or given (None is the plane).
#[derive(Clone, Copy)]
enum Radius<'a, 'py> {
    Default,
    Given(&'a Bound<'py, PyAny>),
}

impl Network {
    /// Validates the keywords (in the order of the signature) and builds the network.
    #[allow(clippy::too_many_arguments)]
    fn build(
        density_per_km2: Option<&Bound<'_, PyAny>>,
        alpha: Option<&Bound<'_, PyAny>>,
        m: Option<&Bound<'_, PyAny>>,
        omega: Option<&Bound<'_, PyAny>>,
        k: Option<&Bound<'_, PyAny>>,
        heights: Option<&Bound<'_, PyAny>>,
        radius_m: Radius<'_, '_>,
        channel: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let d = default_network();
        let density_per_km2 = match density_per_km2 {
            Some(v) => real_in(
                "density_per_km2",
                v,
                DENSITY_MIN_PER_M2 * 1e6,
                DENSITY_MAX_PER_M2 * 1e6,
                " per km²",
            )?,
            None => d.lambda_per_km2(),
        };
        let alpha = alpha.map_or(Ok(d.alpha()), |v| real("alpha", v))?;
        let m = m.map_or(Ok(d.fading().m), |v| real("m", v))?;
        let omega = omega.map_or(Ok(d.fading().omega), |v| real("omega", v))?;
        let k = k.map_or(Ok(d.k()), |v| {
            integer("k", v, 1, K_MAX as u64).map(|k| k as usize)
        })?;
        let heights = heights.map_or(Ok(d.heights().clone()), heights_from_py)?;
        let region = match radius_m {
            Radius::Default => d.region(),
            Radius::Given(r) if r.is_none() => Region::Plane,
            Radius::Given(r) => Region::Disk {
                radius: real("radius_m", r)?,
            },
        };
        let channel = match channel {
            None => None,
            Some(c) if c.is_none() => None,
            Some(c) if c.is_instance_of::<PyDict>() => {
                Some(Channel::from_state(c.cast::<PyDict>()?)?)
            }
            Some(c) => Some(
                c.cast::<Channel>()
                    .map_err(|_| {
                        crate::errors::wrong_type(
                            "channel",
                            "a uavcomp.Channel, a dict of its keywords or None",
                            c,
                        )
                    })?
                    .borrow()
                    .clone(),
            ),
        };
        let inner = RsNetwork::builder()
            .density_per_km2(density_per_km2)
            .alpha(alpha)
            .nakagami(m, omega)
            .k(k)
            .heights(heights)
            .region(region)
            .channel(
                channel
                    .as_ref()
                    .map_or_else(stochgeo::Channel::paper, |c| c.inner.clone()),
            )
            .build()
            .map_err(model_error)?;
        Ok(Self {
            inner,
            density_per_km2,
            channel: channel.filter(|c| !c.inner.is_paper() || !c.args.is_empty()),
        })
    }

    fn heights_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match self.inner.heights() {
            HeightLaw::Fixed(h) => Ok(PyFloat::new(py, *h).into_any()),
            other => {
                let (lo, hi) = other.range();
                Ok(PyTuple::new(py, [lo, hi])?.into_any())
            }
        }
    }

    fn radius_py(&self) -> Option<f64> {
        match self.inner.region() {
            Region::Plane => None,
            Region::Disk { radius } => Some(radius),
        }
    }

    /// The keywords that rebuild this network, in the signature's order.
    fn keywords<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("density_per_km2", self.density_per_km2)?;
        d.set_item("alpha", self.inner.alpha())?;
        d.set_item("m", self.inner.fading().m)?;
        d.set_item("omega", self.inner.fading().omega)?;
        d.set_item("k", self.inner.k())?;
        d.set_item("heights", self.heights_py(py)?)?;
        d.set_item("radius_m", self.radius_py())?;
        if let Some(c) = &self.channel {
            d.set_item("channel", Py::new(py, c.clone())?)?;
        }
        Ok(d)
    }
}

/// A Python float object (the signature's defaults are objects, so that an explicit `None`
/// differs from an omitted keyword).
fn pyfloat(x: f64) -> Py<PyAny> {
    Python::attach(|py| PyFloat::new(py, x).into_any().unbind())
}

/// A Python int object (a signature default).
fn pyint(x: usize) -> Py<PyAny> {
    Python::attach(|py| {
        x.into_pyobject(py)
            .map_or_else(|_| py.None(), |v| v.into_any().unbind())
    })
}

/// The heights of `net` as the keyword takes them (a signature default).
fn pyheights(net: &RsNetwork) -> Py<PyAny> {
    Python::attach(|py| {
        let (lo, hi) = net.heights().range();
        PyTuple::new(py, [lo, hi]).map_or_else(|_| py.None(), |t| t.into_any().unbind())
    })
}

#[pymethods]
impl Network {
    #[new]
    #[pyo3(
        signature = (
            density_per_km2=pyfloat(default_network().lambda_per_km2()),
            alpha=pyfloat(default_network().alpha()),
            m=pyfloat(default_network().fading().m),
            omega=pyfloat(default_network().fading().omega),
            k=pyint(default_network().k()),
            heights=pyheights(default_network()),
            radius_m=pyfloat(default_network().radius()),
            channel=None
        ),
        text_signature = "(density_per_km2=16.0, alpha=2.8, m=2.0, omega=1.0, k=4, heights=(50.0, 300.0), radius_m=3000.0, channel=None)"
    )]
    #[allow(clippy::too_many_arguments, clippy::needless_pass_by_value)]
    fn new(
        py: Python<'_>,
        density_per_km2: Py<PyAny>,
        alpha: Py<PyAny>,
        m: Py<PyAny>,
        omega: Py<PyAny>,
        k: Py<PyAny>,
        heights: Py<PyAny>,
        radius_m: Py<PyAny>,
        channel: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let r = radius_m.bind(py);
        Self::build(
            Some(density_per_km2.bind(py)),
            Some(alpha.bind(py)),
            Some(m.bind(py)),
            Some(omega.bind(py)),
            Some(k.bind(py)),
            Some(heights.bind(py)),
            Radius::Given(r),
            channel.as_ref(),
        )
    }

    /// UAV density λ per km², as given.
    #[getter]
    fn density_per_km2(&self) -> f64 {
        self.density_per_km2
    }
    /// Path-loss exponent α (dimensionless).
    #[getter]
    fn alpha(&self) -> f64 {
        self.inner.alpha()
    }
    /// Nakagami shape m (dimensionless).
    #[getter]
    fn m(&self) -> f64 {
        self.inner.fading().m
    }
    /// Nakagami spread Ω (dimensionless power gain).
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.fading().omega
    }
    /// CoMP set size k (UAVs).
    #[getter]
    fn k(&self) -> usize {
        self.inner.k()
    }
    /// UAV heights in m: one float (fixed height) or (Hmin, Hmax) (uniform law).
    #[getter]
    fn heights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.heights_py(py)
    }
    /// Disk radius R in m; None on the infinite plane.
    #[getter]
    fn radius_m(&self) -> Option<f64> {
        self.radius_py()
    }
    /// The channel (a :class:`Channel`; the paper's when none was given).
    #[getter]
    fn channel(&self) -> Channel {
        self.channel.clone().unwrap_or_else(|| Channel {
            args: ChannelArgs::default(),
            inner: stochgeo::Channel::paper(),
        })
    }

    /// The prepared analysis of this network.
    ///
    /// Parameters
    /// ----------
    /// analysis : str, default "best"
    ///     ``"best"`` (the most accurate analysis that applies), ``"exact"``,
    ///     ``"conditional-gamma"``, ``"paper"`` (Theorem 3 as printed) or a Gamma variant
    ///     ``"gamma-<signal>-<interference>"`` with signal in literal, corrected,
    ///     exact-moments and interference in literal, campbell, excluded.
    ///
    /// Returns
    /// -------
    /// Evaluator
    ///     The analysis, prepared once; ``Evaluator.analysis`` names the one that answers.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     An unknown analysis name.
    /// UnsupportedError
    ///     The analysis cannot evaluate this network (the message says why).
    /// TypeError
    ///     ``analysis`` is not a str.
    #[pyo3(signature = (analysis=None), text_signature = "(self, analysis='best')")]
    fn evaluator(&self, py: Python<'_>, analysis: Option<Bound<'_, PyAny>>) -> PyResult<Evaluator> {
        let name = analysis.map_or(Ok("best".to_string()), |a| text("analysis", &a))?;
        let net = self.inner.clone();
        let ev = if name == "best" {
            py.detach(move || net.best_evaluator())
        } else {
            let a = Analysis::parse(&name).ok_or_else(|| {
                invalid(
                    "analysis",
                    format!("'{name}'"),
                    format!(
                        "one of best, paper, {}",
                        Analysis::all()
                            .iter()
                            .map(Analysis::name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?;
            py.detach(move || net.evaluator(a))
        };
        Ok(Evaluator::new(Arc::new(ev.map_err(model_error)?)))
    }

    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = self.keywords(py)?;
        d.set_item("version", STATE_VERSION)?;
        Ok(d)
    }

    fn __setstate__(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let version: Option<u32> = state
            .get_item("version")?
            .map(|v| v.extract())
            .transpose()?;
        if version != Some(STATE_VERSION) {
            return Err(invalid(
                "pickled Network state version",
                format!("{version:?}"),
                format!("{STATE_VERSION} (pickled by another version of uavcomp)"),
            ));
        }
        let get = |k: &str| state.get_item(k);
        let radius = get("radius_m")?;
        *self = Self::build(
            get("density_per_km2")?.as_ref(),
            get("alpha")?.as_ref(),
            get("m")?.as_ref(),
            get("omega")?.as_ref(),
            get("k")?.as_ref(),
            get("heights")?.as_ref(),
            radius.as_ref().map_or(Radius::Default, Radius::Given),
            get("channel")?.as_ref(),
        )?;
        Ok(())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf, slf.borrow().__getstate__(slf.py())?)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Self>()
            .is_ok_and(|o| o.borrow().inner == self.inner)
    }

    fn __hash__(&self) -> PyResult<isize> {
        value_hash(&self.inner)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let f = |x: f64| py_repr(py, x);
        let heights = match self.inner.heights() {
            HeightLaw::Fixed(h) => f(*h),
            other => {
                let (lo, hi) = other.range();
                format!("({}, {})", f(lo), f(hi))
            }
        };
        let radius = self.radius_py().map_or_else(|| "None".into(), f);
        let mut s = format!(
            "uavcomp.Network(density_per_km2={}, alpha={}, m={}, omega={}, k={}, heights={heights}, radius_m={radius}",
            f(self.density_per_km2),
            f(self.inner.alpha()),
            f(self.inner.fading().m),
            f(self.inner.fading().omega),
            self.inner.k(),
        );
        if let Some(c) = &self.channel {
            s.push_str(", channel=");
            s.push_str(&c.__repr__(py)?);
        }
        s.push(')');
        Ok(s)
    }
}
