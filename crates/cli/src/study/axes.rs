//! The axes of a study: each one's values (a list, or a range computed so that it prints
//! cleanly), written as its key's type under its key's current name, each value once; each key
//! swept by at most one axis and never also in `[fixed]`; how one value is set into a point's
//! scenario table.

use super::plan::{Axis, COMMON_DROPS_AXES, MAX_POINTS, MAX_STEPS, StudyFile};
use crate::scenario::ScenarioArgs;
use crate::{Error, Result};
use std::path::Path;

/// Sets an axis value in one point's scenario table: `name` is a key of [`ScenarioArgs`], or
/// `channel.<key>` for one key of its `[channel]` table (the other keys as `[fixed.channel]`
/// sets them). Unknown keys are refused when the table is parsed, naming the key.
pub(super) fn set_axis_value(t: &mut toml::Table, name: &str, v: toml::Value) -> Result<()> {
    let Some((table, key)) = name.split_once('.') else {
        t.insert(name.into(), v);
        return Ok(());
    };
    if table != "channel" || key.is_empty() || key.contains('.') {
        return Err(Error::invalid(
            "axis name",
            format!("'{name}'"),
            "a key of the scenario, or channel.<key> for a key of the [channel] table",
        ));
    }
    match t
        .entry("channel")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
    {
        toml::Value::Table(ch) => {
            ch.insert(key.into(), v);
            Ok(())
        }
        other => Err(Error::invalid(
            "channel",
            other.to_string(),
            "a table (the [fixed.channel] keys)",
        )),
    }
}

/// One axis value written as its key's type under the key's current name: the value set alone
/// into a scenario, read back as [`ScenarioArgs`] (which checks its type, naming the key) and
/// written again. Returns (the axis name, the value): `variant` becomes `analysis`, an α of `3`
/// becomes `3.0`, a channel table its canonical keys.
fn normalise(name: &str, v: &toml::Value, origin: &Path) -> Result<(String, toml::Value)> {
    let mut t = toml::Table::new();
    set_axis_value(&mut t, name, v.clone())?;
    let back = ScenarioArgs::from_table(t, origin)?.to_table()?;
    let channel_key = name.strip_prefix("channel.");
    let single = |t: &toml::Table| t.iter().next().map(|(k, v)| (k.clone(), v.clone()));
    let out = match (channel_key, back.get("channel")) {
        (Some(_), Some(toml::Value::Table(ch))) => {
            single(ch).map(|(k, v)| (format!("channel.{k}"), v))
        }
        // The whole-table axis: `{}` (the paper's channel) writes no key at all.
        (None, None) if name == "channel" => {
            Some(("channel".into(), toml::Value::Table(toml::Table::new())))
        }
        (None, _) => single(&back),
        _ => None,
    };
    out.ok_or_else(|| {
        Error::invalid(
            format!("axis {name}"),
            v,
            "a value of the key the axis names",
        )
    })
}

/// The key an axis sweeps, as [`normalise`] names it (from its first value).
fn canonical_name(a: &Axis, values: &[toml::Value], origin: &Path) -> Result<String> {
    match values.first() {
        Some(v) => Ok(normalise(&a.name, v, origin)?.0),
        None => Ok(a.name.clone()),
    }
}

/// The values of axis `a` as written (a list) or computed (a range), before normalisation.
fn raw_values(a: &Axis) -> Result<Vec<toml::Value>> {
    let name = format!("axis {}", a.name);
    match (&a.values, &a.range) {
        (Some(v), None) => {
            if v.is_empty() || v.len() > MAX_STEPS {
                return Err(Error::invalid(
                    format!("{name}: number of values"),
                    v.len(),
                    format!("1 ..= {MAX_STEPS}"),
                ));
            }
            Ok(v.clone())
        }
        (None, Some(r)) => {
            if !(1..=MAX_STEPS).contains(&r.steps) {
                return Err(Error::invalid(
                    format!("{name}: steps"),
                    r.steps,
                    format!("1 ..= {MAX_STEPS}"),
                ));
            }
            for (what, x) in [("from", r.from), ("to", r.to)] {
                if !x.is_finite() || (r.log && x <= 0.0) {
                    return Err(Error::invalid(
                        format!("{name}: {what}"),
                        x,
                        if r.log {
                            "> 0 and finite (log = true)"
                        } else {
                            "finite"
                        },
                    ));
                }
            }
            if r.steps == 1 && r.from != r.to {
                return Err(Error::invalid(
                    format!("{name}: range"),
                    format!("from = {}, to = {}, steps = 1", r.from, r.to),
                    "steps >= 2 from `from` to `to`, or from = to for one value (one step cannot reach both)",
                ));
            }
            let f = |i: usize| {
                // The end points exactly as written; interior points evenly spaced and rounded
                // to 12 significant digits, so that they print as the decimals intended.
                let t = i as f64 / (r.steps - 1) as f64;
                let x = if r.log {
                    (r.from.ln() + (r.to.ln() - r.from.ln()) * t).exp()
                } else {
                    r.from + (r.to - r.from) * t
                };
                output::num::round_sig(x, 12)
            };
            Ok((0..r.steps)
                .map(|i| {
                    toml::Value::Float(match i {
                        0 => r.from,
                        _ if i + 1 == r.steps => r.to,
                        _ => f(i),
                    })
                })
                .collect())
        }
        _ => Err(Error::invalid(
            name,
            "both or neither of values and range",
            "exactly one of `values = [...]` or `range = { from, to, steps, log }`",
        )),
    }
}

/// The study with every axis named by its key and each axis' values normalised (the file's
/// canonical form), and each axis' values. Refused, naming both sides: a value twice on one
/// axis, two axes of one key, an axis whose key `[fixed]` also sets, an axis of the whole
/// `[channel]` table beside `[fixed.channel]` keys or `channel.<key>` axes, `common_drops` off
/// the scheme axes, more than [`MAX_POINTS`] points.
///
/// # Errors
/// [`Error::Invalid`] as above; [`Error::Parse`] for a value of the wrong type (naming the key).
pub(super) fn resolve_axes(
    file: StudyFile,
    origin: &Path,
) -> Result<(StudyFile, Vec<Vec<toml::Value>>)> {
    let mut norm = file;
    let axes = norm.axes.clone();
    let mut all = Vec::with_capacity(axes.len());
    for (i, a) in axes.iter().enumerate() {
        let raw = raw_values(a)?;
        let key = canonical_name(a, &raw, origin)?;
        let mut values = Vec::with_capacity(raw.len());
        for v in &raw {
            let (_, n) = normalise(&a.name, v, origin)?;
            if let Some(j) = values.iter().position(|w| *w == n) {
                return Err(Error::invalid(
                    format!("axis {key}: values"),
                    format!("{n} twice (values {} and {})", j + 1, values.len() + 1),
                    "each value once (a repeated value would be a repeated point)",
                ));
            }
            values.push(n);
        }
        if a.common_drops && !COMMON_DROPS_AXES.contains(&key.as_str()) {
            return Err(Error::invalid(
                format!("axis {key}: common_drops"),
                true,
                format!(
                    "only on the axes {} (they change the CoMP scheme, not the drops)",
                    COMMON_DROPS_AXES.join(", ")
                ),
            ));
        }
        let ax = &mut norm.axes[i];
        ax.name.clone_from(&key);
        if ax.values.is_some() {
            ax.values = Some(values.clone());
        }
        all.push(values);
    }
    check_keys(&norm)?;
    let mut n: u128 = 1;
    for v in &all {
        n = n.saturating_mul(v.len() as u128);
    }
    if n > MAX_POINTS as u128 {
        let lens: Vec<String> = all.iter().map(|v| v.len().to_string()).collect();
        return Err(Error::invalid(
            "number of points",
            format!(
                "{n} ({}, the product of the axes' lengths)",
                lens.join(" × ")
            ),
            format!("<= {MAX_POINTS}"),
        ));
    }
    Ok((norm, all))
}

/// Each key swept by one axis at most, and not in `[fixed]` as well.
fn check_keys(file: &StudyFile) -> Result<()> {
    let fixed = file.fixed.to_table()?;
    let fixed_channel = match fixed.get("channel") {
        Some(toml::Value::Table(t)) => t.clone(),
        _ => toml::Table::new(),
    };
    for (i, a) in file.axes.iter().enumerate() {
        if let Some((j, b)) = file.axes[..i]
            .iter()
            .enumerate()
            .find(|(_, b)| b.name == a.name)
        {
            return Err(Error::invalid(
                format!("axes {} and {}", j + 1, i + 1),
                format!("both sweep {}", b.name),
                "one axis per key (list all its values on one axis)",
            ));
        }
        let both =
            "a key either in [fixed] or swept by an axis, not both (the axis would silently win)";
        if let Some(key) = a.name.strip_prefix("channel.") {
            if let Some(v) = fixed_channel.get(key) {
                return Err(Error::invalid(
                    format!("axis {}", a.name),
                    format!("swept while [fixed.channel] sets {key} = {v}"),
                    both,
                ));
            }
            if let Some(b) = file.axes.iter().find(|b| b.name == "channel") {
                return Err(Error::invalid(
                    format!("axis {}", a.name),
                    format!("beside the axis {} (whole [channel] tables)", b.name),
                    "not together: sweep the whole [channel] table or single keys of it",
                ));
            }
        } else if a.name == "channel" {
            if let Some((k, v)) = fixed_channel.iter().next() {
                return Err(Error::invalid(
                    "axis channel",
                    format!("swept while [fixed.channel] sets {k} = {v}"),
                    "whole [channel] tables on the axis (put the fixed keys into each) or single keys as channel.<key> axes",
                ));
            }
        } else if let Some(v) = fixed.get(&a.name) {
            return Err(Error::invalid(
                format!("axis {}", a.name),
                format!("swept while [fixed] sets {} = {v}", a.name),
                both,
            ));
        }
    }
    Ok(())
}
