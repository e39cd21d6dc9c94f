//! [`ElementSpec`]: an element as it is written in TOML and JSON (names of
//! docs/model.md §1, SI values), and its validated conversion to an [`Element`].
//!
//! The keys are the registry's ([`super::param`]): `model`, then each scalar
//! parameter the law declares, then `beta_vec` or `psi` for gbw. Nothing in
//! this file names a parameter; a new law's parameters are read and written
//! here as soon as its table lists them.

use super::generalized::DEFAULT_BETA_VEC;
use super::param::{names, Param};
use super::{Element, GeneralizedBoucWen, ModelKind};
use crate::error::{Error, Result};
use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::BTreeMap;
use std::fmt;

/// Key of the law.
const MODEL: &str = "model";
/// Key of gbw's shape vector β⃗ (six numbers, paper order).
const BETA_VEC: &str = "beta_vec";
/// Key of gbw's phase values ψ₁…ψ₆ (alternative to `beta_vec`).
const PSI: &str = "psi";

/// An element law and its parameters, as in files (SI values; each
/// parameter's unit and default in its law's `PARAMS` table and
/// [`Param::info`]).
///
/// Required: the law's parameters without a default (`k` always; linear
/// `b`; bilinear `alpha`, `x_y`; bw `alpha`, `n`, `beta`, `gamma`; ww the
/// same and `phi`; gbw `alpha`, `n`, `c`). Optional: `b` (0 for nonlinear
/// laws), `A` (1), and for gbw either `beta_vec` or `psi` (default: the
/// shape of docs/model.md §1).
#[derive(Debug, Clone, PartialEq)]
pub struct ElementSpec {
    /// The law.
    pub model: ModelKind,
    /// Scalar values given (SI), by parameter.
    pub values: BTreeMap<Param, f64>,
    /// Shape vector β⃗ (six numbers, paper order), gbw.
    pub beta_vec: Option<Vec<f64>>,
    /// Phase values ψ₁…ψ₆ (alternative to `beta_vec`), gbw.
    pub psi: Option<Vec<f64>>,
}

impl ElementSpec {
    /// An empty spec of a law.
    pub fn new(model: ModelKind) -> Self {
        ElementSpec { model, values: BTreeMap::new(), beta_vec: None, psi: None }
    }

    /// A scalar parameter's value, if given.
    pub fn get(&self, p: Param) -> Option<f64> {
        self.values.get(&p).copied()
    }

    /// Set a scalar parameter; errors on one that does not belong to this law.
    pub fn set(&mut self, p: Param, value: f64) -> Result<()> {
        if !self.model.has(p) {
            return Err(not_of(p.name(), self.model));
        }
        self.values.insert(p, value);
        Ok(())
    }

    /// The law's parameter of key `name`, or an error naming the allowed ones.
    pub fn param_of(model: ModelKind, name: &str) -> Result<Param> {
        Param::from_name(name).filter(|p| model.has(*p)).ok_or_else(|| not_of(name, model))
    }

    /// Validate and build the element. The error names the parameter.
    pub fn to_element(&self) -> Result<Element> {
        let m = self.model;
        if let Some(p) = self.values.keys().find(|p| !m.has(**p)) {
            return Err(not_of(p.name(), m));
        }
        if m != ModelKind::Gbw && (self.beta_vec.is_some() || self.psi.is_some()) {
            return Err(Error::Spec(format!("`{BETA_VEC}`/`{PSI}` apply only to model gbw, not {m}")));
        }
        if let Some(l) = m.params().iter().find(|l| l.default.is_none() && self.get(l.param).is_none()) {
            return Err(Error::Spec(format!("missing parameter `{}` for model {m}", l.param)));
        }
        let value = |p: Param| self.get(p).or_else(|| m.param(p).and_then(|l| l.default)).unwrap_or(f64::NAN);
        let beta_vec = if m == ModelKind::Gbw { self.shape_vector()? } else { DEFAULT_BETA_VEC };
        let e = Element::from_values(m, value, beta_vec);
        e.validate()?;
        Ok(e)
    }

    /// gbw's β⃗ from `beta_vec` or `psi`, or the default.
    fn shape_vector(&self) -> Result<[f64; 6]> {
        let six = |name: &str, v: &Vec<f64>| -> Result<[f64; 6]> {
            <[f64; 6]>::try_from(v.as_slice())
                .map_err(|_| Error::Spec(format!("`{name}` must have 6 numbers (paper order), got {}", v.len())))
        };
        match (&self.beta_vec, &self.psi) {
            (Some(_), Some(_)) => Err(Error::Spec(format!("give either `{BETA_VEC}` or `{PSI}`, not both"))),
            (Some(b), None) => six(BETA_VEC, b),
            (None, Some(p)) => GeneralizedBoucWen::beta_from_psi(six(PSI, p)?),
            (None, None) => Ok(DEFAULT_BETA_VEC),
        }
    }

    /// The spec of an element (every parameter written out).
    pub fn from_element(e: &Element) -> Self {
        let mut s = ElementSpec::new(e.kind());
        for l in e.kind().params() {
            s.values.insert(l.param, e.get(l.param));
        }
        if let Element::Gbw(g) = e {
            s.beta_vec = Some(g.beta_vec.to_vec());
        }
        s
    }
}

fn not_of(name: &str, m: ModelKind) -> Error {
    Error::Spec(format!("parameter `{name}` does not apply to model {m} (allowed: {})", names(&m.param_list())))
}

/// Every key an element table may hold, for serde's "expected one of".
fn keys() -> &'static [&'static str] {
    static KEYS: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
    KEYS.get_or_init(|| {
        let mut v = vec![MODEL];
        v.extend(Param::SCALARS.iter().map(|p| p.name()));
        v.extend([BETA_VEC, PSI]);
        v
    })
}

impl Serialize for ElementSpec {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(None)?;
        map.serialize_entry(MODEL, &self.model)?;
        for (p, v) in &self.values {
            map.serialize_entry(p.name(), v)?;
        }
        if let Some(b) = &self.beta_vec {
            map.serialize_entry(BETA_VEC, b)?;
        }
        if let Some(p) = &self.psi {
            map.serialize_entry(PSI, p)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for ElementSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct SpecVisitor;
        impl<'de> Visitor<'de> for SpecVisitor {
            type Value = ElementSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an element table (model and its parameters)")
            }
            fn visit_map<M: MapAccess<'de>>(self, mut map: M) -> std::result::Result<ElementSpec, M::Error> {
                let mut model = None;
                let mut values = BTreeMap::new();
                let (mut beta_vec, mut psi) = (None, None);
                while let Some(key) = map.next_key::<String>()? {
                    let twice = |k: &'static str| de::Error::duplicate_field(k);
                    match key.as_str() {
                        MODEL if model.is_some() => return Err(twice(MODEL)),
                        MODEL => model = Some(map.next_value::<ModelKind>()?),
                        BETA_VEC if beta_vec.is_some() => return Err(twice(BETA_VEC)),
                        BETA_VEC => beta_vec = Some(map.next_value::<Vec<f64>>()?),
                        PSI if psi.is_some() => return Err(twice(PSI)),
                        PSI => psi = Some(map.next_value::<Vec<f64>>()?),
                        k => match Param::SCALARS.into_iter().find(|p| p.name() == k) {
                            Some(p) if values.contains_key(&p) => return Err(twice(p.name())),
                            Some(p) => {
                                values.insert(p, map.next_value::<f64>()?);
                            }
                            None => return Err(de::Error::unknown_field(k, keys())),
                        },
                    }
                }
                let model = model.ok_or_else(|| de::Error::missing_field(MODEL))?;
                Ok(ElementSpec { model, values, beta_vec, psi })
            }
        }
        deserializer.deserialize_map(SpecVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_and_foreign_parameters_are_named() {
        let mut s = ElementSpec::new(ModelKind::Bilinear);
        s.set(Param::K, 1e5).unwrap();
        s.set(Param::Alpha, 0.1).unwrap();
        let msg = s.to_element().unwrap_err().to_string();
        assert!(msg.contains("missing parameter `x_y`"), "{msg}");
        s.set(Param::XY, 1e-3).unwrap();
        assert!(s.to_element().is_ok());
        let msg = s.set(Param::Phi, 1.0).unwrap_err().to_string();
        assert!(msg.contains("`phi`") && msg.contains("bilinear"), "{msg}");
        s.values.insert(Param::Phi, 1.0);
        let msg = s.to_element().unwrap_err().to_string();
        assert!(msg.contains("`phi`") && msg.contains("bilinear"), "{msg}");
    }

    #[test]
    fn toml_form_follows_the_registry() {
        // every law's defaults fill in, in registry order, and round-trip
        let text = "model = \"bw\"\nk = 2e5\nalpha = 0.1\nn = 1.0\nbeta = 300.0\ngamma = 200.0\n";
        let s: ElementSpec = toml::from_str(text).unwrap();
        let e = s.to_element().unwrap();
        assert_eq!(e.get(Param::A), 1.0);
        assert_eq!(e.get(Param::B), 0.0);
        let written = toml::to_string(&ElementSpec::from_element(&e)).unwrap();
        let keys: Vec<&str> = written.lines().map(|l| l.split(" = ").next().unwrap()).collect();
        assert_eq!(keys, ["model", "k", "b", "alpha", "n", "beta", "gamma", "A"]);
        let back: ElementSpec = toml::from_str(&written).unwrap();
        assert_eq!(back.to_element().unwrap(), e);
        // unknown and repeated keys are refused with the key named
        let err = toml::from_str::<ElementSpec>("model = \"bw\"\nkappa = 1.0\n").unwrap_err().to_string();
        assert!(err.contains("unknown field `kappa`") && err.contains("`alpha`"), "{err}");
        let err = toml::from_str::<ElementSpec>("k = 1.0\n").unwrap_err().to_string();
        assert!(err.contains("missing field `model`"), "{err}");
        let err = serde_json::from_str::<ElementSpec>(r#"{"model": "bw", "k": 1.0, "k": 2.0}"#).unwrap_err().to_string();
        assert!(err.contains("duplicate field `k`"), "{err}");
    }

    #[test]
    fn round_trip_through_element() {
        let e = Element::Gbw(GeneralizedBoucWen::default());
        let back = ElementSpec::from_element(&e).to_element().unwrap();
        assert_eq!(e, back);
    }
}
