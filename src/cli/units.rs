//! Units on the command line and in printed tables.

use hysfit::hysteresis::Param;

/// Longest deflection a length flag accepts (m): a suspension element
/// travels centimetres; a metre is far beyond any.
pub const MAX_LENGTH_M: f64 = 1.0;

/// Parse a length with its unit: `8mm`, `0.008m`, `8 mm`, `500um`. A bare
/// number is refused (is `8` metres or millimetres?). At most
/// [`MAX_LENGTH_M`].
pub fn parse_length(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let (num, scale) = if let Some(v) = t.strip_suffix("mm") {
        (v, 1e-3)
    } else if let Some(v) = t.strip_suffix("um").or_else(|| t.strip_suffix("µm")) {
        (v, 1e-6)
    } else if let Some(v) = t.strip_suffix('m') {
        (v, 1.0)
    } else {
        if t.parse::<f64>().is_ok() {
            return Err(format!("`{s}` has no unit: write e.g. {t}mm or {t}m"));
        }
        return Err(format!("`{s}` is not a length: use e.g. 8mm or 0.008m (units m, mm, um)"));
    };
    let v: f64 = num.trim().parse().map_err(|_| format!("`{s}` is not a length: use e.g. 8mm or 0.008m"))?;
    let v = v * scale;
    if !(v.is_finite() && v > 0.0) {
        Err(format!("`{s}`: a length must be finite and > 0"))
    } else if v > MAX_LENGTH_M {
        Err(format!("`{s}`: at most {MAX_LENGTH_M} m (a suspension deflection)"))
    } else {
        Ok(v)
    }
}

/// A parameter value with its unit, for people (`k = 219.9 kN/m`).
pub fn show_param(name: &str, v: f64) -> String {
    format!("{name} = {}", show_value(name, v))
}

/// A parameter's value with its unit (`219.9 kN/m`), as the registry
/// displays it ([`Param::show`]); a name outside it plainly.
pub fn show_value(name: &str, v: f64) -> String {
    Param::from_name(name).map_or_else(|| format!("{v:.5}"), |p| p.show(v))
}

/// A 95 % interval in the unit [`show_param`] uses (`[215.3, 224.1] kN/m`).
pub fn show_interval(name: &str, ci: Option<(f64, f64)>) -> String {
    let Some((lo, hi)) = ci else { return "not identifiable".into() };
    Param::from_name(name).map_or_else(|| format!("[{lo:.5}, {hi:.5}]"), |p| p.show_interval(lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_with_units() {
        assert_eq!(parse_length("8mm").unwrap(), 8e-3);
        assert_eq!(parse_length("0.008m").unwrap(), 0.008);
        assert_eq!(parse_length("8 mm").unwrap(), 8e-3);
        assert_eq!(parse_length("500um").unwrap(), 5e-4);
        assert!(parse_length("0.5").unwrap_err().contains("no unit"));
        assert!(parse_length("8 furlongs").is_err());
        assert!(parse_length("-1mm").is_err());
        assert!(parse_length("1000m").unwrap_err().contains("at most 1 m"));
        assert_eq!(parse_length("1m").unwrap(), 1.0);
    }
}
