//! One scenario: the single definition behind `eval`'s flags, `eval --config` TOML, a study's
//! `[fixed]` table and every study point. Validation happens once, in [`ScenarioArgs::resolve`],
//! through the library's validating constructors, before any work starts.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;
use uavcomp::montecarlo::{RunConfig, Scheme};
use uavcomp::stochgeo::{
    Analysis, HeightLaw, MAX_INTERFERENCE_FREE_PROBABILITY, MAX_THRESHOLD, MIN_THRESHOLD, Network,
};

/// Most drops per scenario: 10¹² (about 11 days at 10⁶ drops/s; the chunk index stays far below
/// any stream limit).
pub const MAX_DROPS: u64 = 1_000_000_000_000;
/// Most coverage thresholds per scenario.
pub const MAX_THRESHOLDS: usize = 1000;
/// Thresholds are limited to ±`MAX_THRESHOLD_DB` dB: the engine's bound.
pub use uavcomp::montecarlo::MAX_THRESHOLD_DB;
/// Seeds are at most 2⁶³ − 1: TOML integers are signed 64-bit, and a study file must be able
/// to state every seed a flag can.
pub const MAX_SEED: u64 = i64::MAX as u64;

/// The parameters of one scenario; every field is optional and falls back to the paper's
/// defaults (Section VI). The same struct is the `eval` flags, the keys of `eval --config FILE`,
/// a study's `[fixed]` table and the names its axes may sweep.
#[derive(clap::Args, Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioArgs {
    /// Path-loss exponent α (dimensionless) [default 2.8].
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// UAV density λ (per km²) [default 16].
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lambda: Option<f64>,
    /// Nakagami shape m (dimensionless, ≥ 0.5) [default 2].
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub m: Option<f64>,
    /// Nakagami spread Ω (W, > 0) [default 1].
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// Minimum UAV height Hmin (m) [default 50]; Hmin = Hmax gives fixed heights.
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hmin: Option<f64>,
    /// Maximum UAV height Hmax (m) [default 300].
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hmax: Option<f64>,
    /// One height for every UAV (m, ≥ 0): the same as Hmin = Hmax = height, so a study can
    /// sweep a fixed height as one axis. Not together with `hmin` / `hmax`.
    #[arg(long, conflicts_with_all = ["hmin", "hmax"])]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// Radius R of the simulated disk (m) [default 3000].
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Scheme: proposed (the network's k), without, conventional, conventional<n>, nearest3d,
    /// nearest3d<n>, delaunay; proposed<k> is shorthand for proposed with --k k
    /// [default proposed].
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scheme: Option<String>,
    /// The network's CoMP size k (≥ 1) [default 4, or the size the scheme's name states]: the
    /// proposed scheme's set size and the n of a bare conventional / nearest3d; must equal the
    /// number in the scheme's name if it has one (1 for `without`, 3 for `delaunay`).
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<usize>,
    /// Monte Carlo drops (1 ..= 10¹²) [default 200000].
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drops: Option<u64>,
    /// Seed of the per-chunk random streams (0 ..= 2⁶³ − 1) [default 1].
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// SIR thresholds (dB), comma separated [default -10,-5,0,5,10].
    #[arg(
        long = "thresholds-db",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thresholds_db: Option<Vec<f64>>,
    /// Analysis: paper, conditional-gamma, exact, gamma-<lemma1>-<lemma2>, or best [default
    /// best: the most accurate available]. An error for schemes without analysis. (`variant`
    /// is its former name, still accepted.)
    #[arg(long, alias = "variant")]
    #[serde(default, alias = "variant", skip_serializing_if = "Option::is_none")]
    pub analysis: Option<String>,
    /// The channel: LoS/NLoS environment, link budget (SINR), antennas, association; in TOML a
    /// `[channel]` table (an overlay replaces it whole). Default: the paper's channel.
    #[command(flatten)]
    #[serde(
        default,
        skip_serializing_if = "crate::channel_args::ChannelArgs::is_empty"
    )]
    pub channel: crate::channel_args::ChannelArgs,
}

/// A scenario's resolved parameter values (the study CSV's parameter columns), SI units except
/// λ (per km²) and thresholds (dB), as at the edges of the program.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Params {
    /// Path-loss exponent α.
    pub alpha: f64,
    /// Density λ (per km²).
    pub lambda_per_km2: f64,
    /// Nakagami m.
    pub m: f64,
    /// Nakagami spread Ω (W).
    pub omega: f64,
    /// Hmin (m).
    pub hmin_m: f64,
    /// Hmax (m).
    pub hmax_m: f64,
    /// Disk radius (m).
    pub radius_m: f64,
    /// The scheme's stable name.
    pub scheme: String,
    /// CoMP set size.
    pub k: usize,
    /// Monte Carlo drops.
    pub drops: u64,
    /// Seed.
    pub seed: u64,
    /// The channel's keys ([`crate::channel_args::ChannelArgs::summary`]: `key=value;…`), ""
    /// for the paper's channel (then not serialised, so outputs of paper-channel scenarios keep
    /// their bytes).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub channel: String,
}

/// A validated scenario: everything needed to compute, checked before any work starts.
#[derive(Clone, Debug)]
pub struct Scenario {
    params: Params,
    network: Network,
    scheme: Scheme,
    thresholds_db: Vec<f64>,
    variant: Option<Analysis>,
    run: RunConfig,
    rate_defined: bool,
}

fn check_f64(name: &str, x: f64, ok: bool, valid: &str) -> Result<f64> {
    if x.is_finite() && ok {
        Ok(x)
    } else {
        Err(Error::invalid(name, x, valid))
    }
}

/// Parses an analysis name (`best` = the network's most accurate one).
///
/// # Errors
/// An unknown name, with the list of valid ones.
pub fn parse_analysis(v: &str, net: &Network) -> Result<Analysis> {
    if v == "best" {
        return Ok(net.best_analysis());
    }
    Analysis::parse(v).ok_or_else(|| {
        let names: Vec<String> = Analysis::all().iter().map(Analysis::name).collect();
        Error::invalid(
            "analysis (--analysis)",
            format!("'{v}'"),
            format!("one of best, paper, {}", names.join(", ")),
        )
    })
}

impl ScenarioArgs {
    /// Reads a TOML file holding any of the keys (unknown keys are an error naming them).
    ///
    /// # Errors
    /// [`Error::Input`] naming the path if it cannot be read; [`Error::Parse`] if it does not
    /// parse.
    pub fn from_toml_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::input(path, e))?;
        toml::from_str(&text).map_err(|e| Error::Parse {
            path: path.into(),
            message: e.to_string(),
        })
    }

    /// The keys set in `self` as a TOML table (for overlays and study axes).
    ///
    /// # Errors
    /// A seed above [`MAX_SEED`] (TOML integers are signed).
    pub fn to_table(&self) -> Result<toml::Table> {
        if let Some(s) = self.seed.filter(|&s| s > MAX_SEED) {
            return Err(Error::invalid("seed", s, format!("<= {MAX_SEED}")));
        }
        if let Some(d) = self.drops.filter(|&d| d > MAX_DROPS) {
            return Err(Error::invalid("drops", d, format!("1 ..= {MAX_DROPS}")));
        }
        toml::Table::try_from(self).map_err(|e| Error::Parse {
            path: "scenario".into(),
            message: e.to_string(),
        })
    }

    /// Reads a scenario back from a table (unknown keys and wrong types name the key).
    ///
    /// # Errors
    /// As above.
    pub fn from_table(t: toml::Table, origin: &Path) -> Result<Self> {
        toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| Error::Parse {
                path: origin.into(),
                message: e.to_string(),
            })
    }

    /// `self` with every key that `over` sets replaced by `over`'s value.
    ///
    /// # Errors
    /// As [`Self::to_table`].
    pub fn overlaid(&self, over: &Self) -> Result<Self> {
        let mut t = self.to_table()?;
        t.extend(over.to_table()?);
        Self::from_table(t, Path::new("--flags"))
    }

    /// Validates every parameter and builds the model, the engine's configuration and the
    /// analysis choice. Nothing is computed.
    ///
    /// # Errors
    /// [`Error::Invalid`] / [`Error::Model`] / [`Error::Engine`] naming the parameter, its value
    /// and the valid range.
    pub fn resolve(&self) -> Result<Scenario> {
        let alpha = self.alpha.unwrap_or(2.8);
        let lambda = self.lambda.unwrap_or(16.0);
        let m = self.m.unwrap_or(2.0);
        let omega = self.omega.unwrap_or(1.0);
        let (hmin, hmax) = self.heights()?;
        let radius = self.radius.unwrap_or(3000.0);
        let drops = self.drops.unwrap_or(200_000);
        let seed = self.seed.unwrap_or(1);
        let thresholds_db = self
            .thresholds_db
            .clone()
            .unwrap_or_else(|| vec![-10.0, -5.0, 0.0, 5.0, 10.0]);
        // Values the model's own checks would accept but that only produce overflow or stalls
        // are rejected by the model's constructors; here: the program's own limits.
        check_f64(
            "density λ (--lambda, per km²)",
            lambda,
            lambda > 0.0,
            "> 0 and finite",
        )?;
        if !(1..=MAX_DROPS).contains(&drops) {
            return Err(Error::invalid(
                "drops (--drops)",
                drops,
                format!("1 ..= {MAX_DROPS}"),
            ));
        }
        if seed > MAX_SEED {
            return Err(Error::invalid(
                "seed (--seed)",
                seed,
                format!("0 ..= {MAX_SEED}"),
            ));
        }
        if thresholds_db.is_empty() || thresholds_db.len() > MAX_THRESHOLDS {
            return Err(Error::invalid(
                "number of thresholds (--thresholds-db)",
                thresholds_db.len(),
                format!("1 ..= {MAX_THRESHOLDS}"),
            ));
        }
        for &t in &thresholds_db {
            check_f64(
                "threshold (--thresholds-db, dB)",
                t,
                t.abs() <= MAX_THRESHOLD_DB,
                &format!("finite, within ±{MAX_THRESHOLD_DB} dB"),
            )?;
        }
        let heights = if hmin == hmax {
            HeightLaw::Fixed(hmin)
        } else {
            HeightLaw::Uniform {
                min: hmin,
                max: hmax,
            }
        };
        let network = Network::builder()
            .alpha(alpha)
            .density_per_km2(lambda)
            .nakagami(m, omega)
            .heights(heights)
            .disk(radius)
            .k(self.network_k()?)
            .channel(self.channel.channel()?)
            .build()?;
        let scheme = Scheme::parse_for(self.scheme_text(), network.k())?;
        let has_analysis = matches!(scheme, Scheme::Proposed | Scheme::WithoutComp);
        let variant = match (&self.analysis, has_analysis) {
            (Some(v), false) => {
                return Err(Error::invalid(
                    "analysis (--analysis)",
                    format!("'{v}' with scheme {}", scheme.name(network.k())),
                    "given only for schemes with an analysis (proposed, proposed<k>, without)",
                ));
            }
            (Some(v), true) => Some(parse_analysis(v, &network)?),
            (None, true) => Some(network.best_analysis()),
            (None, false) => None,
        };
        let run = RunConfig::new(
            network.clone(),
            vec![scheme],
            thresholds_db.clone(),
            drops,
            seed,
        )?;
        let k = scheme.size(network.k());
        // The engine's rule: with noise every served drop has a finite SINR.
        let rate_defined = uavcomp::montecarlo::interference_free_probability(&network, k)
            <= MAX_INTERFERENCE_FREE_PROBABILITY;
        Ok(Scenario {
            params: Params {
                alpha,
                lambda_per_km2: lambda,
                m,
                omega,
                hmin_m: hmin,
                hmax_m: hmax,
                radius_m: radius,
                scheme: scheme.name(network.k()),
                k,
                drops,
                seed,
                channel: self.channel.summary(),
            },
            network,
            scheme,
            thresholds_db,
            variant,
            run,
            rate_defined,
        })
    }

    /// (Hmin, Hmax) in m: `height` for both, or `hmin` / `hmax` (defaults 50 and 300 m).
    /// `height` beside `hmin` or `hmax` is refused rather than one silently winning (a study's
    /// `[fixed]` `hmin` with a `height` axis would otherwise mean two things).
    fn heights(&self) -> Result<(f64, f64)> {
        let Some(h) = self.height else {
            return Ok((self.hmin.unwrap_or(50.0), self.hmax.unwrap_or(300.0)));
        };
        if let Some((name, v)) = [("hmin", self.hmin), ("hmax", self.hmax)]
            .into_iter()
            .find_map(|(n, v)| v.map(|v| (n, v)))
        {
            return Err(Error::invalid(
                "UAV height (height, m)",
                format!("{h} together with {name} = {v}"),
                "either height alone (every UAV at that height) or hmin/hmax, not both",
            ));
        }
        check_f64(
            "UAV height (--height, m)",
            h,
            h >= 0.0,
            ">= 0 and finite (the model bounds it further)",
        )?;
        Ok((h, h))
    }

    fn scheme_text(&self) -> &str {
        self.scheme.as_deref().unwrap_or("proposed")
    }

    /// The network's CoMP size k: `--k`, else the size the scheme's name states
    /// (`proposed3`, `conventional2`, `without` = 1, `delaunay` = 3), else the network's
    /// default. A `--k` that disagrees with the size the name states is an error naming both
    /// (never one silently winning).
    fn network_k(&self) -> Result<usize> {
        let name = self.scheme_text();
        let stated = Scheme::stated_size(name).map_err(|_| {
            Error::invalid(
                "scheme (--scheme)",
                format!("'{name}'"),
                "proposed, proposed<k>, without, conventional, conventional<n>, nearest3d, nearest3d<n> or delaunay (n, k >= 1)",
            )
        })?;
        match (self.k, stated) {
            (Some(k), _) if k == 0 || k > 1024 => {
                Err(Error::invalid("CoMP set size (--k)", k, "1 ..= 1024"))
            }
            (Some(k), Some(s)) if s != k => Err(Error::invalid(
                "CoMP set size (--k)",
                format!("{k} with scheme {name} (which states {s})"),
                format!(
                    "{s} (the size the scheme's name states), or unset, or a scheme name without a number"
                ),
            )),
            (Some(k), _) | (None, Some(k)) => Ok(k),
            (None, None) => Ok(uavcomp::montecarlo::PAPER_K),
        }
    }
}

impl Scenario {
    /// The resolved parameter values.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// The network model (its k = the scheme's set size).
    pub fn network(&self) -> &Network {
        &self.network
    }
    /// The scheme.
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }
    /// Thresholds (dB).
    pub fn thresholds_db(&self) -> &[f64] {
        &self.thresholds_db
    }
    /// The analysis variant of `--variant` (default best); `None` for schemes without analysis.
    pub fn variant(&self) -> Option<Analysis> {
        self.variant
    }
    /// Whether the scheme has an analysis (proposed<k>, without).
    pub fn has_analysis(&self) -> bool {
        self.variant.is_some()
    }
    /// The engine's configuration.
    pub fn run_config(&self) -> &RunConfig {
        &self.run
    }
    /// The same scenario whose simulation also histograms S, I and the SIR on log-spaced bins
    /// (lo, hi, bins) each (S and I in W of normalised received power, the SIR linear): the
    /// engine's `RunConfig::with_histograms`, counted per chunk and merged exactly.
    ///
    /// # Errors
    /// [`Error::Engine`] for bounds or bin counts the engine refuses.
    pub fn with_histograms(mut self, bins: [(f64, f64, usize); 3]) -> Result<Self> {
        self.run = self.run.with_histograms(bins)?;
        Ok(self)
    }
    /// Whether the ergodic rate is defined: P(N ≤ k) ≤ 1e-6 on the disk (`docs/model.md`,
    /// short and interference-free drops).
    pub fn rate_defined(&self) -> bool {
        self.rate_defined
    }
    /// The reason the rate is not reported, if it is not.
    pub fn rate_note(&self) -> Option<String> {
        (!self.rate_defined).then(|| {
            format!(
                "ergodic rate not reported: P(N <= {}) > {MAX_INTERFERENCE_FREE_PROBABILITY} (drops without interferer make it infinite; enlarge the region or the density)",
                self.params.k
            )
        })
    }
    /// A one-line description for messages.
    pub fn context(&self) -> String {
        let p = &self.params;
        format!(
            "scheme {}, α = {}, λ = {} /km², m = {}, Ω = {}, heights {}–{} m, R = {} m",
            p.scheme, p.alpha, p.lambda_per_km2, p.m, p.omega, p.hmin_m, p.hmax_m, p.radius_m
        )
    }
    /// Analysis coverage at the thresholds and (if defined) the ergodic rate in nats, by
    /// `variant`; every number checked finite. Thresholds outside the analysis' range
    /// ([`MIN_THRESHOLD`] … [`MAX_THRESHOLD`], −50 … +60 dB; the simulation's is ±200 dB) have
    /// no analysis value (`None`, with the reason in [`Analysed::outside`]); the others and the
    /// rate are computed.
    ///
    /// # Errors
    /// [`Error::Analysis`] from the route; [`Error::NonFinite`].
    pub fn analyse(&self, variant: Analysis) -> Result<Analysed> {
        let name = variant.name();
        let wrap = |source| Error::Analysis {
            variant: name.clone(),
            source,
        };
        let lin: Vec<f64> = self
            .thresholds_db
            .iter()
            .map(|t| 10f64.powf(t / 10.0))
            .collect();
        let within = |g: f64| (MIN_THRESHOLD..=MAX_THRESHOLD).contains(&g);
        let inside: Vec<f64> = lin.iter().copied().filter(|&g| within(g)).collect();
        let ev = self.network.evaluator(variant).map_err(wrap)?;
        let values = if inside.is_empty() {
            Vec::new()
        } else {
            ev.coverage(&inside).map_err(wrap)?
        };
        let ctx = self.context();
        let mut values = values.into_iter();
        let mut coverage = Vec::with_capacity(lin.len());
        let mut outside = Vec::new();
        for (&g, t) in lin.iter().zip(&self.thresholds_db) {
            if within(g) {
                let p = values.next().ok_or_else(|| Error::NonFinite {
                    what: format!("analysis {name} coverage at {t} dB (missing)"),
                    value: f64::NAN,
                    context: ctx.clone(),
                })?;
                coverage.push(Some(finite(
                    &format!("analysis {name} coverage at {t} dB"),
                    p,
                    &ctx,
                )?));
            } else {
                coverage.push(None);
                outside.push(format!("{t}"));
            }
        }
        let outside = (!outside.is_empty()).then(|| {
            format!(
                "analysis {name}: threshold{} {} dB outside its range {} … {} dB (the simulation's is ±{MAX_THRESHOLD_DB} dB): no analysis value there",
                if outside.len() == 1 { "" } else { "s" },
                outside.join(", "),
                10.0 * MIN_THRESHOLD.log10(),
                10.0 * MAX_THRESHOLD.log10(),
            )
        });
        let rate = if self.rate_defined {
            let r = ev.ergodic_rate().map_err(wrap)?;
            Some(finite(&format!("analysis {name} ergodic rate"), r, &ctx)?)
        } else {
            None
        };
        Ok(Analysed {
            coverage,
            outside,
            rate_nats: rate,
        })
    }
}

/// What an analysis gave for one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysed {
    /// Coverage per threshold (dimensionless); `None` where the threshold is outside the
    /// analysis' range.
    pub coverage: Vec<Option<f64>>,
    /// Why some thresholds have no value (names them and the range); `None` if all have one.
    pub outside: Option<String>,
    /// The ergodic rate (nats), where defined.
    pub rate_nats: Option<f64>,
}

use crate::error::finite;
