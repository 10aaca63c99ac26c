//! How the CoMP set of the typical user is chosen, and the schemes' text forms.
//!
//! The CoMP size k is a parameter of the model and exists once, in [`stochgeo::Network`]:
//! [`Scheme::Proposed`] uses the network's k. [`Scheme::WithoutComp`] (1 UAV) and
//! [`Scheme::DelaunayTriangle`] (3 UAVs) have their size by definition; the baselines
//! [`Scheme::Conventional`] and [`Scheme::Nearest3d`] carry their own n, which is part of *how*
//! they choose (the n strongest, the n nearest in 3D), not a second k.

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// The CoMP size the bare name `proposed` states when a text must say which k it was written
/// for: the paper's k = 4, the default of [`stochgeo::Network::builder`] (a test checks that
/// the two agree). Names at any other k carry their number (`proposed2`).
pub const PAPER_K: usize = 4;

/// How the CoMP set Φ0 of the typical user is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Scheme {
    /// The paper's scheme: the network's k UAVs chosen by its association rule (by default the
    /// k nearest by horizontal distance; the k largest average received powers under
    /// [`stochgeo::Association::StrongestAverage`]).
    Proposed,
    /// No CoMP: the one UAV the association rule picks (the nearest by horizontal distance, or
    /// the strongest on average).
    WithoutComp,
    /// Conventional CoMP, a baseline: the n UAVs of largest instantaneous received power
    /// d^{−α}‖h‖² (CSI-based exhaustive search). n is the baseline's own parameter.
    Conventional {
        /// Number of UAVs the baseline selects.
        n: usize,
    },
    /// A baseline: the n UAVs nearest in 3D distance (largest mean received power of the
    /// paper's channel). n is the baseline's own parameter.
    Nearest3d {
        /// Number of UAVs the baseline selects.
        n: usize,
    },
    /// The three UAVs whose projected Delaunay triangle contains the user (Fig. 2).
    DelaunayTriangle,
}

/// A scheme's text form before a network gives it a k: the scheme's kind and the CoMP size the
/// text states, if it states one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Text {
    /// `proposed` (None) or `proposed<K>` (Some(K)).
    Proposed(Option<usize>),
    /// `without`.
    Without,
    /// `conventional` (None: n = the network's k) or `conventional<n>`.
    Conventional(Option<usize>),
    /// `nearest3d` (None: n = the network's k) or `nearest3d<n>`.
    Nearest3d(Option<usize>),
    /// `delaunay`.
    Delaunay,
}

impl Text {
    fn parse(s: &str) -> Result<Self> {
        let unknown = || Error::UnknownScheme(s.to_string());
        let num = |prefix: &str| -> Option<Result<Option<usize>>> {
            let rest = s.strip_prefix(prefix)?;
            if rest.is_empty() {
                return Some(Ok(None));
            }
            Some(
                rest.parse::<usize>()
                    .ok()
                    .filter(|&n| n >= 1)
                    .map(Some)
                    .ok_or_else(unknown),
            )
        };
        match s {
            "without" => return Ok(Self::Without),
            "delaunay" => return Ok(Self::Delaunay),
            _ => {}
        }
        if let Some(n) = num("conventional") {
            return n.map(Self::Conventional);
        }
        if let Some(n) = num("nearest3d") {
            return n.map(Self::Nearest3d);
        }
        if let Some(n) = num("proposed") {
            return n.map(Self::Proposed);
        }
        Err(unknown())
    }
}

impl Scheme {
    /// CoMP set size on a network whose CoMP size is `k`: k for the proposed scheme, 1 without
    /// CoMP, 3 for the Delaunay triangle, the baseline's own n otherwise.
    pub fn size(&self, k: usize) -> usize {
        match self {
            Self::Proposed => k,
            Self::WithoutComp => 1,
            Self::Conventional { n } | Self::Nearest3d { n } => *n,
            Self::DelaunayTriangle => 3,
        }
    }

    /// The stable name of the scheme on a network whose CoMP size is `k`: `proposed` at the
    /// paper's k ([`PAPER_K`]) and `proposed<k>` otherwise, `without`, `conventional<n>`,
    /// `nearest3d<n>`, `delaunay`. [`Scheme::parse_for`] reads it back at the same k.
    pub fn name(&self, k: usize) -> String {
        match self {
            Self::Proposed if k == PAPER_K => "proposed".into(),
            Self::Proposed => format!("proposed{k}"),
            other => other.to_string(),
        }
    }

    /// Parses a scheme's text on a network whose CoMP size is `k`.
    ///
    /// `proposed` is the network's k; `proposed<K>` is accepted as shorthand only when K = k;
    /// `conventional` / `nearest3d` without a number select n = k UAVs, with a number n their
    /// own n; `without` and `delaunay` as named.
    ///
    /// # Errors
    /// [`Error::UnknownScheme`] for a text that names no scheme; [`Error::SchemeConflict`]
    /// naming both values when `proposed<K>` states a K other than the network's k.
    pub fn parse_for(s: &str, k: usize) -> Result<Self> {
        Ok(match Text::parse(s)? {
            Text::Proposed(Some(stated)) if stated != k => {
                return Err(Error::SchemeConflict {
                    scheme: s.to_string(),
                    stated,
                    k,
                });
            }
            Text::Proposed(_) => Self::Proposed,
            Text::Without => Self::WithoutComp,
            Text::Conventional(n) => Self::Conventional { n: n.unwrap_or(k) },
            Text::Nearest3d(n) => Self::Nearest3d { n: n.unwrap_or(k) },
            Text::Delaunay => Self::DelaunayTriangle,
        })
    }

    /// The CoMP set size a scheme's text states by itself, if it states one: K of
    /// `proposed<K>`, n of `conventional<n>` / `nearest3d<n>`, 1 for `without`, 3 for
    /// `delaunay`; `None` for `proposed`, `conventional` and `nearest3d` (whose size is the
    /// network's k). A front end that builds the network from flags uses it as the network's k
    /// when none is given.
    ///
    /// # Errors
    /// [`Error::UnknownScheme`] for a text that names no scheme.
    pub fn stated_size(s: &str) -> Result<Option<usize>> {
        Ok(match Text::parse(s)? {
            Text::Proposed(n) | Text::Conventional(n) | Text::Nearest3d(n) => n,
            Text::Without => Some(1),
            Text::Delaunay => Some(3),
        })
    }
}

/// A scheme as the engine evaluates it: the scheme and the CoMP size k of its network (the
/// members of a common-drops run may differ in k, never in anything else).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Target {
    /// The scheme.
    pub(crate) scheme: Scheme,
    /// The network's k.
    pub(crate) k: usize,
}

impl Target {
    /// The CoMP set size ([`Scheme::size`] at the network's k).
    pub(crate) fn size(self) -> usize {
        self.scheme.size(self.k)
    }

    /// Every scheme of `schemes` on one network of CoMP size `k`.
    pub(crate) fn all_of(schemes: &[Scheme], k: usize) -> Vec<Self> {
        schemes.iter().map(|&scheme| Self { scheme, k }).collect()
    }
}

impl std::fmt::Display for Scheme {
    /// The scheme's name without a network: `proposed` (the network's k), `without`,
    /// `conventional<n>`, `nearest3d<n>`, `delaunay`; [`Scheme::name`] gives the name that
    /// states k.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Proposed => f.write_str("proposed"),
            Self::WithoutComp => f.write_str("without"),
            Self::Conventional { n } => write!(f, "conventional{n}"),
            Self::Nearest3d { n } => write!(f, "nearest3d{n}"),
            Self::DelaunayTriangle => f.write_str("delaunay"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bare_name_states_the_default_network_k() {
        assert_eq!(stochgeo::Network::builder().build().unwrap().k(), PAPER_K);
    }

    #[test]
    fn names_round_trip_at_every_k() {
        for k in [1, 2, 4, 7, 1000] {
            for s in [
                Scheme::Proposed,
                Scheme::WithoutComp,
                Scheme::Conventional { n: 3 },
                Scheme::Nearest3d { n: 1 },
                Scheme::DelaunayTriangle,
            ] {
                assert_eq!(
                    Scheme::parse_for(&s.name(k), k).unwrap(),
                    s,
                    "{s} at k = {k}"
                );
                assert_eq!(Scheme::parse_for(&s.to_string(), k).unwrap(), s);
            }
        }
        assert_eq!(Scheme::Proposed.name(4), "proposed");
        assert_eq!(Scheme::Proposed.name(2), "proposed2");
    }

    #[test]
    fn a_stated_k_must_agree_with_the_network() {
        assert_eq!(Scheme::parse_for("proposed3", 3).unwrap(), Scheme::Proposed);
        let e = Scheme::parse_for("proposed3", 2).unwrap_err();
        assert_eq!(
            e,
            Error::SchemeConflict {
                scheme: "proposed3".into(),
                stated: 3,
                k: 2
            }
        );
        let msg = e.to_string();
        assert!(msg.contains("proposed3") && msg.contains("k = 2"), "{msg}");
        // Bare baselines take the network's k; numbered ones keep their own n.
        assert_eq!(
            Scheme::parse_for("conventional", 5).unwrap(),
            Scheme::Conventional { n: 5 }
        );
        assert_eq!(
            Scheme::parse_for("nearest3d2", 5).unwrap(),
            Scheme::Nearest3d { n: 2 }
        );
    }

    #[test]
    fn bad_texts_are_unknown_schemes() {
        for s in [
            "",
            "proposed0",
            "conventional0",
            "nearest3d-1",
            "proposedx",
            "foo",
        ] {
            assert!(
                matches!(Scheme::parse_for(s, 4), Err(Error::UnknownScheme(_))),
                "{s}"
            );
            assert!(Scheme::stated_size(s).is_err(), "{s}");
        }
        assert_eq!(Scheme::stated_size("proposed").unwrap(), None);
        assert_eq!(Scheme::stated_size("proposed6").unwrap(), Some(6));
        assert_eq!(Scheme::stated_size("without").unwrap(), Some(1));
        assert_eq!(Scheme::stated_size("delaunay").unwrap(), Some(3));
        assert_eq!(Scheme::stated_size("conventional").unwrap(), None);
    }
}
