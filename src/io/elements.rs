//! Element files: one element (`model = "bw"`, parameters at top level), or
//! a calibrated set (`[A.bw]`, `[B.gbw]`, …) as `hysfit calibrate --out`
//! writes it. Both are read by `hysfit simulate`.

use super::toml_error;
use crate::error::{Error, Result};
use crate::hysteresis::{Element, ElementSpec, ModelKind};
use crate::vehicle::Group;
use std::collections::BTreeMap;

/// Calibrated elements by group (`A`, `B`) and law.
pub type ElementSet = BTreeMap<Group, BTreeMap<ModelKind, ElementSpec>>;

/// TOML of one element.
pub fn element_to_toml(e: &Element) -> String {
    toml::to_string(&ElementSpec::from_element(e)).expect("element specs serialise")
}

/// TOML of a calibrated set, with a comment header.
pub fn set_to_toml(header: &str, set: &ElementSet) -> String {
    let mut out = String::new();
    for line in header.lines() {
        out.push_str("# ");
        out.push_str(line);
        out.push('\n');
    }
    out.push_str(&toml::to_string(set).expect("element sets serialise"));
    out
}

/// Parse one element.
pub fn parse_element(text: &str, origin: &str) -> Result<Element> {
    // a calibrated set where one element is expected: say so, rather than
    // serde's "invalid type: map, expected f64"
    if let Ok(table) = text.parse::<toml::Table>() {
        let groups: Vec<&String> = table.keys().filter(|k| table[k.as_str()].is_table()).collect();
        if !table.contains_key("model") && !groups.is_empty() {
            let names: Vec<String> = groups.iter().map(|g| format!("[{g}]")).collect();
            return Err(Error::Input(format!(
                "{origin}: a calibrated set (tables {}), where a single element is expected (model = \"bw\", k = …, as `hysfit identify --out` writes)",
                names.join(", ")
            )));
        }
    }
    let spec: ElementSpec = toml::from_str(text).map_err(|e| toml_error(origin, text, &e))?;
    spec.to_element().map_err(|e| Error::Input(format!("{origin}: {e}")))
}

/// Parse a calibrated set and validate every element in it.
pub fn parse_set(text: &str, origin: &str) -> Result<ElementSet> {
    let set: ElementSet = toml::from_str(text).map_err(|e| toml_error(origin, text, &e))?;
    for (g, laws) in &set {
        for (m, spec) in laws {
            if spec.model != *m {
                return Err(Error::Input(format!("{origin}: [{g}.{m}] has model = \"{}\"", spec.model)));
            }
            spec.to_element().map_err(|e| Error::Input(format!("{origin}: [{g}.{m}]: {e}")))?;
        }
    }
    Ok(set)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::GeneralizedBoucWen;

    #[test]
    fn a_set_where_an_element_is_expected_is_named_as_such() {
        let mut set = ElementSet::new();
        set.entry(Group::A).or_default().insert(ModelKind::Gbw, ElementSpec::from_element(&Element::Gbw(GeneralizedBoucWen::default())));
        let e = parse_element(&set_to_toml("h", &set), "cal.toml").unwrap_err().to_string();
        assert!(e.starts_with("cal.toml: a calibrated set (tables [A]), where a single element is expected"), "{e}");
    }

    #[test]
    fn element_round_trips_through_toml() {
        let e = Element::Gbw(GeneralizedBoucWen::default());
        let back = parse_element(&element_to_toml(&e), "t.toml").unwrap();
        assert_eq!(e, back);
    }

    #[test]
    fn set_round_trips_and_checks_model_key() {
        let mut set = ElementSet::new();
        let e = Element::Gbw(GeneralizedBoucWen::default());
        set.entry(Group::A).or_default().insert(ModelKind::Gbw, ElementSpec::from_element(&e));
        let text = set_to_toml("test", &set);
        assert_eq!(parse_set(&text, "s.toml").unwrap(), set);
        let bad = text.replace("model = \"gbw\"", "model = \"bw\"");
        assert!(parse_set(&bad, "s.toml").is_err());
    }
}
