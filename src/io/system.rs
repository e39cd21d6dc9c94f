//! System files of the oscillator (docs/model.md §9): the mass and one
//! element, as `hysfit oscillate --system` reads them and `hysfit identify
//! --oscillator --out` writes them:
//!
//! ```toml
//! [oscillator]
//! mass_kg = 2.0
//!
//! [element]          # the form of `hysfit identify --out`
//! model = "bw"
//! k = 100000.0
//! alpha = 0.5
//! ...
//! ```

use super::toml_error;
use crate::error::{Error, Result};
use crate::hysteresis::ElementSpec;
use crate::oscillator::Oscillator;
use serde::{Deserialize, Serialize};

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Mass {
    mass_kg: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SystemFile {
    oscillator: Mass,
    element: ElementSpec,
}

/// Parse and validate a system file; errors start with `origin` and name
/// the line or the field.
pub fn parse_system(text: &str, origin: &str) -> Result<Oscillator> {
    let f: SystemFile = toml::from_str(text).map_err(|e| toml_error(origin, text, &e))?;
    let element = f.element.to_element().map_err(|e| Error::Input(format!("{origin}: [element]: {e}")))?;
    Oscillator::new(f.oscillator.mass_kg, element).map_err(|e| Error::Input(format!("{origin}: [oscillator]: {e}")))
}

/// The TOML of a system, with `header` as `#` comment lines.
pub fn system_to_toml(header: &str, o: &Oscillator) -> String {
    let mut out: String = header.lines().map(|l| format!("# {l}\n")).collect();
    let f = SystemFile { oscillator: Mass { mass_kg: o.mass_kg }, element: ElementSpec::from_element(&o.element) };
    out.push_str(&toml::to_string(&f).expect("systems serialise"));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::{BoucWen, Element};

    #[test]
    fn a_system_reads_back_to_the_same_bits() {
        let bw = BoucWen { k: 1.0e5, alpha: 0.5, n: 1.0, beta: 800.0, gamma: -1100.0, a: 1.0, b: 10.0 };
        let o = Oscillator::new(2.0, Element::Bw(bw)).unwrap();
        let text = system_to_toml("identified", &o);
        assert!(text.starts_with("# identified\n[oscillator]\nmass_kg = 2.0\n"), "{text}");
        assert_eq!(parse_system(&text, "s.toml").unwrap(), o);
    }

    #[test]
    fn bad_systems_name_the_field() {
        let e = parse_system("[oscillator]\nmass_kg = -1.0\n[element]\nmodel = \"linear\"\nk = 1.0\nb = 1.0\n", "s.toml").unwrap_err().to_string();
        assert!(e.contains("s.toml") && e.contains("mass_kg") && e.contains("-1"), "{e}");
        let e = parse_system("[oscillator]\nmass = 1.0\n[element]\nmodel = \"linear\"\nk = 1.0\nb = 1.0\n", "s.toml").unwrap_err().to_string();
        assert!(e.contains("s.toml: line 2") && e.contains("mass"), "{e}");
        let e = parse_system("[oscillator]\nmass_kg = 1.0\n", "s.toml").unwrap_err().to_string();
        assert!(e.contains("element"), "{e}");
    }
}
