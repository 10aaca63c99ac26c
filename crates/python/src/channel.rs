//! `uavcomp.Channel`: the CLI's channel keys (`ChannelArgs`, the one definition of a channel's
//! keys for flags, TOML and Python) as a Python value that pickles, compares and prints as the
//! call that builds it.

use crate::args::{integer, real, text};
use crate::errors::invalid;
use crate::value::{reduce, value_hash};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyTuple};
use uavcomp::stochgeo;
use uavcomp_cli::channel_args::ChannelArgs;

/// The air-to-ground channel of a network (the CLI's `--environment`, link-budget, antenna,
/// association, shadowing, handset, combining and interferer-gain flags; every key optional).
///
/// Parameters
/// ----------
/// environment : str, optional
///     LoS/NLoS environment of Al-Hourani et al. (2014): ``"suburban"``, ``"urban"``,
///     ``"dense-urban"`` or ``"high-rise-urban"``; or a 3GPP TR 36.777 aerial scenario:
///     ``"uma-av"``, ``"umi-av"``, ``"rma-av"``. Default: the paper's single-state channel.
/// m_los, m_nlos : float, optional
///     Nakagami m of LoS / NLoS links, in [0.5, 100] (with ``environment``; defaults 2 and 1).
/// alpha_los, alpha_nlos : float, optional
///     Path-loss exponents of LoS / NLoS links, in (0, 10] (with an Al-Hourani
///     ``environment``; default 2).
/// tx_power_dbm : float, optional
///     Transmit power in dBm, in [-50, 80]. Any link-budget key turns the SIR into the SINR
///     (default 30 dBm).
/// frequency_ghz : float, optional
///     Carrier frequency in GHz, in [0.001, 1000] (default 2).
/// bandwidth_mhz : float, optional
///     Bandwidth in MHz, in [1e-6, 1e5] (default 10).
/// noise_figure_db : float, optional
///     Receiver noise figure in dB, in [0, 40] (default 7).
/// antennas : int, optional
///     Transmit antennas per UAV with maximum-ratio transmission, in [1, 64] (default 1).
/// association : str, optional
///     ``"nearest"`` (the paper: the k nearest by horizontal distance) or ``"strongest"``
///     (the k largest average received powers).
/// shadowing : str, optional
///     ``"off"`` (default) or ``"on"``: log-normal shadowing with σ from the environment's
///     source (Al-Hourani et al., GLOBECOM 2014 elevation fits at the carrier; TR 36.777
///     Table B-3), or the constant ``shadowing_db``.
/// shadowing_db : float, optional
///     Constant shadowing σ in dB, in [0, 60], of LoS links (or the single state) and of NLoS
///     links unless ``shadowing_nlos_db``; turns shadowing on.
/// shadowing_nlos_db : float, optional
///     Constant shadowing σ of NLoS links in dB, in [0, 60] (with ``shadowing_db`` and an
///     environment).
/// handset_height_m : float, optional
///     The user's antenna height above ground in m, in [0, 100], at most the lowest UAV (for a
///     3GPP scenario at most 25, 10, 35 m); default 0.
/// combining : str, optional
///     ``"coherent"`` (the paper: the CoMP amplitudes add) or ``"non-coherent"`` (powers add).
/// interferer_gain : str, optional
///     ``"gamma"`` (the paper's Gamma(m, Ω/m)) or ``"projection"`` (an interferer's channel
///     vector projected on its own MRT beam; what N > 1 antennas physically give).
///
/// Raises
/// ------
/// ValueError
///     A value outside its range, an unknown name, or a LoS/NLoS key without ``environment``.
/// TypeError
///     A value of the wrong type (e.g. a bool or a str for a number).
///
/// Examples
/// --------
/// >>> import uavcomp
/// >>> ch = uavcomp.Channel(environment="urban", antennas=4)
/// >>> ch
/// uavcomp.Channel(environment='urban', antennas=4)
/// >>> uavcomp.Channel().is_paper
/// True
#[pyclass(module = "uavcomp")]
#[derive(Clone)]
pub(crate) struct Channel {
    pub(crate) args: ChannelArgs,
    pub(crate) inner: stochgeo::Channel,
}

/// The unit of each channel keyword, as the user gives it.
const CHANNEL_UNITS: [&str; 17] = [
    "", "", "", "", "", " dBm", " GHz", " MHz", " dB", "", "", "", " dB", " dB", " m", "", "",
];

/// A refused channel, blaming the keyword: the library's message speaks of the link budget in
/// Hz; the keyword that caused it is found by building the channel from that key alone (with the
/// environment, which the LoS/NLoS keys need), and named with its value in the user's unit.
fn channel_error(args: &ChannelArgs, message: &str) -> PyErr {
    let message = crate::errors::for_python(message);
    let Ok(serde_json::Value::Object(keys)) = serde_json::to_value(args) else {
        return PyValueError::new_err(format!("invalid channel: {message}"));
    };
    for (key, value) in &keys {
        let mut alone = serde_json::Map::new();
        if let Some(env) = keys.get("environment") {
            alone.insert("environment".into(), env.clone());
        }
        alone.insert(key.clone(), value.clone());
        let fails = serde_json::from_value::<ChannelArgs>(serde_json::Value::Object(alone))
            .map_or(true, |a| a.channel().is_err());
        if fails {
            let unit = CHANNEL_KEYS
                .iter()
                .position(|k| k == key)
                .map_or("", |i| CHANNEL_UNITS[i]);
            let shown = value
                .as_str()
                .map_or_else(|| value.to_string(), |s| format!("'{s}'"));
            return PyValueError::new_err(format!(
                "invalid channel keyword {key} = {shown}{unit}: {message}"
            ));
        }
    }
    PyValueError::new_err(format!("invalid channel: {message}"))
}

/// The keys of a channel in the order of [`ChannelArgs`] (repr, state, getters).
const CHANNEL_KEYS: [&str; 17] = [
    "environment",
    "m_los",
    "m_nlos",
    "alpha_los",
    "alpha_nlos",
    "tx_power_dbm",
    "frequency_ghz",
    "bandwidth_mhz",
    "noise_figure_db",
    "antennas",
    "association",
    "shadowing",
    "shadowing_db",
    "shadowing_nlos_db",
    "handset_height_m",
    "combining",
    "interferer_gain",
];

impl Channel {
    fn build(kw: &[Option<Bound<'_, PyAny>>; 17]) -> PyResult<Self> {
        let num = |i: usize| -> PyResult<Option<f64>> {
            kw[i].as_ref().map(|v| real(CHANNEL_KEYS[i], v)).transpose()
        };
        let word = |i: usize| -> PyResult<Option<String>> {
            kw[i].as_ref().map(|v| text(CHANNEL_KEYS[i], v)).transpose()
        };
        let antennas = kw[9]
            .as_ref()
            .map(|v| integer("antennas", v, 1, stochgeo::MAX_ANTENNAS as u64).map(|n| n as usize))
            .transpose()?;
        let args = ChannelArgs {
            environment: word(0)?,
            m_los: num(1)?,
            m_nlos: num(2)?,
            alpha_los: num(3)?,
            alpha_nlos: num(4)?,
            tx_power_dbm: num(5)?,
            frequency_ghz: num(6)?,
            bandwidth_mhz: num(7)?,
            noise_figure_db: num(8)?,
            antennas,
            association: word(10)?,
            shadowing: word(11)?,
            shadowing_db: num(12)?,
            shadowing_nlos_db: num(13)?,
            handset_height_m: num(14)?,
            combining: word(15)?,
            interferer_gain: word(16)?,
        };
        if args.environment.is_none()
            && (args.m_los.is_some()
                || args.m_nlos.is_some()
                || args.alpha_los.is_some()
                || args.alpha_nlos.is_some())
        {
            return Err(PyValueError::new_err(
                "invalid channel: m_los, m_nlos, alpha_los and alpha_nlos describe the LoS and \
                 NLoS states of an environment: give environment too",
            ));
        }
        // The library's parse errors of these two names print the value as NaN: name it here.
        if let Some(e) = &args.environment
            && e.parse::<stochgeo::Environment>().is_err()
            && e.parse::<stochgeo::AerialScenario>().is_err()
        {
            return Err(invalid(
                "environment",
                format!("'{e}'"),
                uavcomp_cli::channel_args::environment_names(),
            ));
        }
        if let Some(a) = &args.association
            && a.parse::<stochgeo::Association>().is_err()
        {
            let names = [
                stochgeo::Association::NearestHorizontal,
                stochgeo::Association::StrongestAverage,
            ];
            return Err(invalid(
                "association",
                format!("'{a}'"),
                format!("{} or {}", names[0], names[1]),
            ));
        }
        let inner = args
            .channel()
            .map_err(|m| channel_error(&args, &m.to_string()))?;
        Ok(Self { args, inner })
    }

    /// The keys set, in order, as Python values.
    fn items<'py>(&self, py: Python<'py>) -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>> {
        let a = &self.args;
        let f = |x: Option<f64>| x.map(|v| PyFloat::new(py, v).into_any());
        let s = |x: &Option<String>| -> Option<Bound<'py, PyAny>> {
            x.as_ref()
                .map(|v| pyo3::types::PyString::new(py, v).into_any())
        };
        let antennas = a
            .antennas
            .map(|n| n.into_pyobject(py).map(pyo3::Bound::into_any))
            .transpose()?;
        let values = [
            s(&a.environment),
            f(a.m_los),
            f(a.m_nlos),
            f(a.alpha_los),
            f(a.alpha_nlos),
            f(a.tx_power_dbm),
            f(a.frequency_ghz),
            f(a.bandwidth_mhz),
            f(a.noise_figure_db),
            antennas,
            s(&a.association),
            s(&a.shadowing),
            f(a.shadowing_db),
            f(a.shadowing_nlos_db),
            f(a.handset_height_m),
            s(&a.combining),
            s(&a.interferer_gain),
        ];
        Ok(CHANNEL_KEYS
            .iter()
            .zip(values)
            .filter_map(|(k, v)| v.map(|v| (*k, v)))
            .collect())
    }

    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self.items(py)? {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    pub(crate) fn from_state(state: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut kw: [Option<Bound<'_, PyAny>>; 17] = Default::default();
        for (k, v) in state.iter() {
            let key = text("channel state key", &k)?;
            let i = CHANNEL_KEYS.iter().position(|c| *c == key).ok_or_else(|| {
                invalid(
                    "channel state key",
                    format!("'{key}'"),
                    CHANNEL_KEYS.join(", "),
                )
            })?;
            kw[i] = Some(v);
        }
        Self::build(&kw)
    }
}

#[pymethods]
impl Channel {
    #[new]
    #[pyo3(signature = (*, environment=None, m_los=None, m_nlos=None, alpha_los=None, alpha_nlos=None, tx_power_dbm=None, frequency_ghz=None, bandwidth_mhz=None, noise_figure_db=None, antennas=None, association=None, shadowing=None, shadowing_db=None, shadowing_nlos_db=None, handset_height_m=None, combining=None, interferer_gain=None))]
    fn new<'py>(
        environment: Option<Bound<'py, PyAny>>,
        m_los: Option<Bound<'py, PyAny>>,
        m_nlos: Option<Bound<'py, PyAny>>,
        alpha_los: Option<Bound<'py, PyAny>>,
        alpha_nlos: Option<Bound<'py, PyAny>>,
        tx_power_dbm: Option<Bound<'py, PyAny>>,
        frequency_ghz: Option<Bound<'py, PyAny>>,
        bandwidth_mhz: Option<Bound<'py, PyAny>>,
        noise_figure_db: Option<Bound<'py, PyAny>>,
        antennas: Option<Bound<'py, PyAny>>,
        association: Option<Bound<'py, PyAny>>,
        shadowing: Option<Bound<'py, PyAny>>,
        shadowing_db: Option<Bound<'py, PyAny>>,
        shadowing_nlos_db: Option<Bound<'py, PyAny>>,
        handset_height_m: Option<Bound<'py, PyAny>>,
        combining: Option<Bound<'py, PyAny>>,
        interferer_gain: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Self> {
        Self::build(&[
            environment,
            m_los,
            m_nlos,
            alpha_los,
            alpha_nlos,
            tx_power_dbm,
            frequency_ghz,
            bandwidth_mhz,
            noise_figure_db,
            antennas,
            association,
            shadowing,
            shadowing_db,
            shadowing_nlos_db,
            handset_height_m,
            combining,
            interferer_gain,
        ])
    }

    /// True for the paper's channel (one state, SIR, one antenna, nearest association).
    #[getter]
    fn is_paper(&self) -> bool {
        self.inner.is_paper()
    }
    /// The environment's name, or None for the paper's single state.
    #[getter]
    fn environment(&self) -> Option<String> {
        self.args.environment.clone()
    }
    /// Transmit antennas per UAV (1 unless set).
    #[getter]
    fn antennas(&self) -> usize {
        self.inner.antennas()
    }
    /// ``"nearest"`` or ``"strongest"``.
    #[getter]
    fn association(&self) -> String {
        self.inner.association().to_string()
    }
    /// The handset height above ground (m; 0 unless set).
    #[getter]
    fn handset_height_m(&self) -> f64 {
        self.inner.handset_height()
    }
    /// ``"coherent"`` or ``"non-coherent"``.
    #[getter]
    fn combining(&self) -> String {
        self.inner.combining().to_string()
    }
    /// ``"gamma"`` or ``"projection"``.
    #[getter]
    fn interferer_gain(&self) -> String {
        self.inner.interferer_gain().to_string()
    }
    /// ``"on"`` when the links carry log-normal shadowing, else ``"off"``.
    #[getter]
    fn shadowing(&self) -> &'static str {
        if self.inner.shadowing().is_none() {
            "off"
        } else {
            "on"
        }
    }
    /// The noise power normalised by the transmit power and the 1 m free-space gain (in units
    /// of path gain, m^-α); 0 for an SIR channel.
    #[getter]
    fn normalized_noise(&self) -> f64 {
        self.inner.normalized_noise()
    }

    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.state(py)
    }
    fn __setstate__(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        *self = Self::from_state(state)?;
        Ok(())
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf, slf.borrow().state(slf.py())?)
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Self>()
            .is_ok_and(|o| o.borrow().inner == self.inner)
    }
    fn __hash__(&self) -> PyResult<isize> {
        value_hash(&self.inner)
    }
    pub(crate) fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let parts = self
            .items(py)?
            .into_iter()
            .map(|(k, v)| Ok(format!("{k}={}", v.repr()?)))
            .collect::<PyResult<Vec<_>>>()?;
        Ok(format!("uavcomp.Channel({})", parts.join(", ")))
    }
}
