//! The design variables: which network parameter, its bounds, and how the optimiser moves along
//! it (a coordinate s ∈ [0, 1], linear or logarithmic in the parameter).

use crate::{Error, Result};
use std::fmt;
use std::str::FromStr;
use stochgeo::Value;

/// A network parameter a design may vary. Names are those of a study's axes (`docs/studies.md`),
/// so a `[[variable]]` and an `[[axis]]` say the same thing the same way.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Parameter {
    /// One height for every UAV (m): the height law becomes `Fixed(h)`.
    Height,
    /// The lower end Hmin of uniform heights U(Hmin, Hmax) (m); Hmin = Hmax is a fixed height.
    Hmin,
    /// The upper end Hmax of uniform heights (m).
    Hmax,
    /// UAV density λ (per km²).
    Lambda,
    /// The path-loss exponent α of the paper's single-state channel (dimensionless).
    Alpha,
    /// Transmit power of the link budget (dBm).
    TxPowerDbm,
    /// CoMP set size k (integer).
    K,
    /// Transmit antennas per UAV with MRT (integer).
    Antennas,
}

impl Parameter {
    /// Every parameter, in the order of the design point's columns.
    pub const ALL: [Self; 8] = [
        Self::Height,
        Self::Hmin,
        Self::Hmax,
        Self::Lambda,
        Self::Alpha,
        Self::TxPowerDbm,
        Self::K,
        Self::Antennas,
    ];

    /// The name (a study axis's name): `height`, `hmin`, `hmax`, `lambda`, `alpha`,
    /// `channel.tx_power_dbm`, `k`, `channel.antennas`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Height => "height",
            Self::Hmin => "hmin",
            Self::Hmax => "hmax",
            Self::Lambda => "lambda",
            Self::Alpha => "alpha",
            Self::TxPowerDbm => "channel.tx_power_dbm",
            Self::K => "k",
            Self::Antennas => "channel.antennas",
        }
    }

    /// The unit at the program's edge: `m`, `per km²`, `dBm`, or "" (dimensionless, counts).
    pub fn unit(self) -> &'static str {
        match self {
            Self::Height | Self::Hmin | Self::Hmax => "m",
            Self::Lambda => "per km²",
            Self::TxPowerDbm => "dBm",
            Self::Alpha | Self::K | Self::Antennas => "",
        }
    }

    /// Whether the parameter takes integer values only (k, antennas).
    pub fn is_integer(self) -> bool {
        matches!(self, Self::K | Self::Antennas)
    }

    /// The two neighbours of `x` that are `fraction` away in the parameter's physical, linear
    /// unit — (1 ∓ fraction)·x; for the transmit power (dBm) the power in W scaled by
    /// (1 ∓ fraction), i.e. x + 10 log₁₀(1 ∓ fraction) dB; for integers x ∓ 1.
    pub fn neighbours(self, x: f64, fraction: f64) -> [f64; 2] {
        match self {
            Self::K | Self::Antennas => [x - 1.0, x + 1.0],
            Self::TxPowerDbm => [
                x + 10.0 * (1.0 - fraction).log10(),
                x + 10.0 * (1.0 + fraction).log10(),
            ],
            _ => [x * (1.0 - fraction), x * (1.0 + fraction)],
        }
    }

    /// `x` with its unit, for messages: `height = 120 m`.
    pub fn show(self, x: f64) -> String {
        match self.unit() {
            "" => format!("{} = {}", self.name(), Value(x)),
            u => format!("{} = {} {u}", self.name(), Value(x)),
        }
    }
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Parameter {
    type Err = Error;
    /// A study axis's name; `tx_power_dbm` and `antennas` are accepted for the `channel.` keys.
    fn from_str(s: &str) -> Result<Self> {
        let alias = match s {
            "tx_power_dbm" => Some(Self::TxPowerDbm),
            "antennas" => Some(Self::Antennas),
            _ => None,
        };
        alias
            .or_else(|| Self::ALL.into_iter().find(|p| p.name() == s))
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|p| p.name()).collect();
                Error::invalid(
                    "design variable",
                    format!("'{s}'"),
                    format!("one of {}", names.join(", ")),
                )
            })
    }
}

/// One design variable: a parameter and its bounds [lo, hi] (the parameter's unit), moved by
/// the optimiser through s ∈ [0, 1] with x = lo + s·(hi − lo), or geometrically
/// x = lo·(hi/lo)^s when `log` (densities spanning decades). Construct with [`Variable::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    parameter: Parameter,
    lo: f64,
    hi: f64,
    log: bool,
}

impl Variable {
    /// A variable over [lo, hi] (the parameter's unit), spaced geometrically if `log`.
    ///
    /// # Errors
    /// [`Error::Invalid`]: non-finite bounds, lo ≥ hi (an empty or inverted interval; a fixed
    /// value belongs in the scenario), non-integer bounds of an integer parameter, `log` with
    /// lo ≤ 0 or on an integer parameter. Whether the network accepts the bounds is checked
    /// by [`crate::Problem::new`].
    pub fn new(parameter: Parameter, lo: f64, hi: f64, log: bool) -> Result<Self> {
        let name = format!("bounds of {parameter} ({})", unit_or(parameter));
        let shown = format!("[{}, {}]", Value(lo), Value(hi));
        if !lo.is_finite() || !hi.is_finite() {
            return Err(Error::invalid(name, shown, "finite"));
        }
        if lo >= hi {
            return Err(Error::invalid(
                name,
                shown,
                "lo < hi (an empty or inverted interval; put a fixed value in the scenario)",
            ));
        }
        if parameter.is_integer() && (lo.fract() != 0.0 || hi.fract() != 0.0) {
            return Err(Error::invalid(
                name,
                shown,
                "integers (the parameter counts)",
            ));
        }
        if log && (parameter.is_integer() || lo <= 0.0) {
            return Err(Error::invalid(
                format!("log spacing of {parameter}"),
                shown,
                "only for a continuous parameter with lo > 0",
            ));
        }
        Ok(Self {
            parameter,
            lo,
            hi,
            log,
        })
    }

    /// The parameter.
    pub fn parameter(&self) -> Parameter {
        self.parameter
    }

    /// The bounds (lo, hi), in the parameter's unit.
    pub fn bounds(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// Whether the optimiser's coordinate is logarithmic in the parameter.
    pub fn is_log(&self) -> bool {
        self.log
    }

    /// The value at coordinate s ∈ [0, 1]: exactly lo at 0 and hi at 1, rounding kept inside
    /// [lo, hi]; integers rounded to the nearest.
    pub fn at(&self, s: f64) -> f64 {
        let x = if s <= 0.0 {
            self.lo
        } else if s >= 1.0 {
            self.hi
        } else if self.log {
            (self.lo.ln() + s * (self.hi.ln() - self.lo.ln())).exp()
        } else {
            self.lo + s * (self.hi - self.lo)
        };
        let x = if self.parameter.is_integer() {
            x.round()
        } else {
            x
        };
        // A rounding guard for the exp/ln round trip, never a clamp of an error: s was in [0, 1].
        x.max(self.lo).min(self.hi)
    }

    /// The coordinate s ∈ [0, 1] of value x (the inverse of [`Self::at`]).
    pub fn coordinate(&self, x: f64) -> f64 {
        let s = if self.log {
            (x.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (x - self.lo) / (self.hi - self.lo)
        };
        s.clamp(0.0, 1.0)
    }

    /// The integer values lo, lo + 1, …, hi of an integer variable (empty for a continuous one).
    pub fn integers(&self) -> Vec<f64> {
        if !self.parameter.is_integer() {
            return Vec::new();
        }
        let n = (self.hi - self.lo) as usize;
        (0..=n).map(|i| self.lo + i as f64).collect()
    }
}

fn unit_or(p: Parameter) -> &'static str {
    match p.unit() {
        "" => "dimensionless",
        u => u,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_aliases() {
        for p in Parameter::ALL {
            assert_eq!(p.name().parse::<Parameter>().unwrap(), p);
        }
        assert_eq!(
            "tx_power_dbm".parse::<Parameter>().unwrap(),
            Parameter::TxPowerDbm
        );
        let e = "heigth".parse::<Parameter>().unwrap_err().to_string();
        assert!(
            e.contains("'heigth'") && e.contains("channel.antennas"),
            "{e}"
        );
    }

    #[test]
    fn bounds_are_checked() {
        let bad = [
            (Parameter::Height, 10.0, 10.0, false),
            (Parameter::Height, 20.0, 10.0, false),
            (Parameter::Height, f64::NAN, 10.0, false),
            (Parameter::K, 1.0, 4.5, false),
            (Parameter::Height, 0.0, 10.0, true),
            (Parameter::K, 1.0, 4.0, true),
        ];
        for (p, lo, hi, log) in bad {
            let e = Variable::new(p, lo, hi, log).unwrap_err().to_string();
            assert!(e.contains(p.name()), "{e}");
        }
        let e = Variable::new(Parameter::Height, 20.0, 10.0, false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("[20, 10]") && e.contains("lo < hi"), "{e}");
    }

    /// The coordinate map hits the bounds exactly, stays inside them and inverts.
    #[test]
    fn coordinates_map_into_the_bounds() {
        let v = Variable::new(Parameter::Lambda, 0.3, 300.0, true).unwrap();
        assert_eq!(v.at(0.0), 0.3);
        assert_eq!(v.at(1.0), 300.0);
        assert!((v.at(0.5) - (0.3f64 * 300.0).sqrt()).abs() < 1e-12);
        for i in 0..=1000 {
            let s = f64::from(i) / 1000.0;
            let x = v.at(s);
            assert!((0.3..=300.0).contains(&x));
            assert!((v.coordinate(x) - s).abs() < 1e-12);
        }
        let k = Variable::new(Parameter::K, 1.0, 5.0, false).unwrap();
        assert_eq!(k.integers(), vec![1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(k.at(0.49), 3.0);
    }

    #[test]
    fn neighbours_are_ten_percent_in_linear_units() {
        let [lo, hi] = Parameter::TxPowerDbm.neighbours(20.0, 0.1);
        assert!((10f64.powf(lo / 10.0) / 100.0 - 0.9).abs() < 1e-12);
        assert!((10f64.powf(hi / 10.0) / 100.0 - 1.1).abs() < 1e-12);
        assert_eq!(
            Parameter::Height.neighbours(100.0, 0.1),
            [90.0, 110.00000000000001]
        );
        assert_eq!(Parameter::K.neighbours(3.0, 0.1), [2.0, 4.0]);
    }
}
