//! Numbers as a person writes them (ticks, reports, metadata) and exactly for CSV.

/// Rounds `x` to `digits` significant digits (the nearest double to the decimal result), so that
/// `2.4000000000000004` becomes `2.4`. Zero and non-finite values are returned unchanged.
pub fn round_sig(x: f64, digits: usize) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{:.*e}", digits.saturating_sub(1), x)
        .parse()
        .unwrap_or(x)
}

/// Exact CSV form: the shortest text that reads back as the same double, positional for
/// 10⁻⁴ ≤ |x| < 10¹⁶ ("16", "0.25", "-10"), scientific otherwise ("1e-8", "2.5e-7").
/// Deterministic and round-trip exact; `inf`, `-inf`, `NaN` for non-finite values.
pub fn csv(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".into()
    } else if !x.is_finite() {
        if x.is_nan() {
            "NaN".into()
        } else if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else if (1e-4..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Exact CSV form of a study's tables: the shortest text that reads back as the same double —
/// Rust's shortest round-trip digits, written positionally ("0.25", "-10", "3000") or in
/// exponent notation ("1e-5", "2.5e-7", "1e300"), whichever is shorter (positional on a tie),
/// except that whole numbers below 10¹⁶ are always positional (a radius of 3000 m reads "3000",
/// not "3e3"). Never hundreds of digits; `inf`, `-inf`, `NaN` for non-finite values. (The
/// figures' [`csv`] keeps its fixed bands, so their files stay byte-identical.)
pub fn shortest(x: f64) -> String {
    if !x.is_finite() {
        return csv(x);
    }
    let (pos, exp) = (format!("{x}"), format!("{x:e}"));
    let whole = x.fract() == 0.0 && x.abs() < 1e16;
    if exp.len() < pos.len() && !whole {
        exp
    } else {
        pos
    }
}

/// Unicode superscript digits for exponents.
fn superscript(e: i32) -> String {
    let digits = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if e < 0 {
        s.push('⁻');
    }
    for c in e.unsigned_abs().to_string().chars() {
        s.push(digits[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// A number for a person: at most `digits` significant digits, no trailing zeros ("1000", not
/// "1000.0"), a true minus sign ("−10"), and powers of ten for very small or large magnitudes
/// ("10⁻⁶", "2.5×10⁻⁷").
pub fn human(x: f64, digits: usize) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return if x.is_nan() {
            "NaN".into()
        } else if x > 0.0 {
            "∞".into()
        } else {
            "−∞".into()
        };
    }
    let r = round_sig(x, digits);
    let a = r.abs();
    let sign = if r < 0.0 { "−" } else { "" };
    if (1e-3..1e6).contains(&a) {
        return format!("{sign}{a}");
    }
    let e = a.log10().floor() as i32;
    let m = round_sig(a / 10f64.powi(e), digits);
    let (m, e) = if m >= 10.0 { (m / 10.0, e + 1) } else { (m, e) };
    if m == 1.0 {
        format!("{sign}10{}", superscript(e))
    } else {
        format!("{sign}{}×10{}", round_sig(m, digits), superscript(e))
    }
}

/// A tick label: [`human`] with four significant digits (enough for any axis plotters picks).
#[allow(clippy::trivially_copy_pass_by_ref)] // plotters' label-formatter signature
pub fn tick(x: &f64) -> String {
    human(*x, 4)
}

/// Rounds every float in a JSON value to 12 significant digits (integers untouched), so that
/// metadata reads `2.4`, not `2.4000000000000004`.
pub fn tidy_json(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Number(n) if n.is_f64() => {
            if let Some(x) = n.as_f64()
                && let Some(m) = serde_json::Number::from_f64(round_sig(x, 12))
            {
                *n = m;
            }
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(tidy_json),
        serde_json::Value::Object(o) => o.values_mut().for_each(tidy_json),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn human_forms() {
        assert_eq!(human(1000.0, 4), "1000");
        assert_eq!(human(-10.0, 4), "−10");
        assert_eq!(human(2.4000000000000004, 12), "2.4");
        assert_eq!(human(1e-6, 4), "10⁻⁶");
        assert_eq!(human(2.5e-7, 4), "2.5×10⁻⁷");
        assert_eq!(human(3e7, 4), "3×10⁷");
        assert_eq!(human(0.05, 4), "0.05");
        assert_eq!(human(9.99999e-4, 3), "0.001");
        assert_eq!(human(9.99999e-5, 3), "10⁻⁴");
    }

    #[test]
    fn csv_round_trips() {
        for x in [
            0.0,
            16.0,
            -10.0,
            0.25,
            1e-8,
            2.5e-7,
            2.4000000000000004,
            1e300,
            -3.3e-5,
        ] {
            let s = csv(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
        }
        assert_eq!(csv(16.0), "16");
        assert_eq!(csv(1e-8), "1e-8");
    }

    #[test]
    fn shortest_is_exact_and_never_longer_than_either_notation() {
        for (x, want) in [
            (0.0, "0"),
            (16.0, "16"),
            (0.25, "0.25"),
            (-10.0, "-10"),
            (1e-5, "1e-5"),
            (0.001, "1e-3"),
            (0.0123, "0.0123"),
            (1e300, "1e300"),
            (123_456_789.0, "123456789"),
            (3000.0, "3000"),
            (1e15, "1000000000000000"),
            (1e21, "1e21"),
            (1500.5e-3, "1.5005"),
            (7.999_999_999_999_998, "7.999999999999998"),
        ] {
            assert_eq!(shortest(x), want);
        }
        // Round trip and length over many magnitudes (an independent check: both notations).
        let mut x = 1.234_567_890_123e-300_f64;
        while x < 1e300 {
            for v in [x, -x, x * 3.0, 1.0 / 3.0 * x] {
                let s = shortest(v);
                assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
                let whole = v.fract() == 0.0 && v.abs() < 1e16;
                assert!(s.len() <= format!("{v}").len());
                assert!(whole || s.len() <= format!("{v:e}").len(), "{s}");
            }
            x *= 7.3;
        }
    }

    #[test]
    fn json_is_tidied() {
        let mut v = serde_json::json!({"a": [2.4000000000000004, 3], "b": {"c": 0.1 + 0.2}});
        tidy_json(&mut v);
        assert_eq!(v.to_string(), r#"{"a":[2.4,3],"b":{"c":0.3}}"#);
    }
}
