//! [`ElementSpec`]: an element as it is written in TOML and JSON (names of
//! docs/model.md §1, SI values), and its validated conversion to an [`Element`].

use super::{Bilinear, BoucWen, Element, GeneralizedBoucWen, Linear, ModelKind, WangWen};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// An element law and its parameters, as in files. Units: k N/m, b N s/m,
/// x_y m, β, γ, φ, c m⁻ⁿ; α, n, A, β⃗, ψ dimensionless.
///
/// Required: `k` always; linear `b`; bilinear `alpha`, `x_y`; bw `alpha`,
/// `n`, `beta`, `gamma`; ww the same and `phi`; gbw `alpha`, `n`, `c`.
/// Optional: `b` (default 0 for nonlinear laws), `A` (default 1), and for gbw
/// either `beta_vec` or `psi` (default: the shape of docs/model.md §1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementSpec {
    /// The law.
    pub model: ModelKind,
    /// Stiffness k (N/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<f64>,
    /// Viscous coefficient b (N s/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<f64>,
    /// Stiffness ratio α (–).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// Yield displacement x_y (m), bilinear.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_y: Option<f64>,
    /// Exponent n (–).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n: Option<f64>,
    /// β (m⁻ⁿ), bw and ww.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// γ (m⁻ⁿ), bw and ww.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    /// φ (m⁻ⁿ), ww.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi: Option<f64>,
    /// Shape scale c (m⁻ⁿ), gbw.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c: Option<f64>,
    /// A (–).
    #[serde(default, rename = "A", skip_serializing_if = "Option::is_none")]
    pub a: Option<f64>,
    /// Shape vector β⃗ (six numbers, paper order), gbw.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_vec: Option<Vec<f64>>,
    /// Phase values ψ₁…ψ₆ (alternative to `beta_vec`), gbw.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub psi: Option<Vec<f64>>,
}

/// Names of the scalar parameters, in file order.
pub const SCALAR_NAMES: [&str; 10] = ["k", "b", "alpha", "x_y", "n", "beta", "gamma", "phi", "c", "A"];

impl ElementSpec {
    /// An empty spec of a law.
    pub fn new(model: ModelKind) -> Self {
        ElementSpec {
            model,
            k: None,
            b: None,
            alpha: None,
            x_y: None,
            n: None,
            beta: None,
            gamma: None,
            phi: None,
            c: None,
            a: None,
            beta_vec: None,
            psi: None,
        }
    }

    fn slot(&mut self, name: &str) -> Option<&mut Option<f64>> {
        Some(match name {
            "k" => &mut self.k,
            "b" => &mut self.b,
            "alpha" => &mut self.alpha,
            "x_y" => &mut self.x_y,
            "n" => &mut self.n,
            "beta" => &mut self.beta,
            "gamma" => &mut self.gamma,
            "phi" => &mut self.phi,
            "c" => &mut self.c,
            "A" => &mut self.a,
            _ => return None,
        })
    }

    /// Read a scalar parameter by its file name.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.clone().slot(name).and_then(|s| *s)
    }

    /// Set a scalar parameter by its file name; errors on an unknown name or
    /// one that does not belong to this law.
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        if !Self::applicable(self.model).contains(&name) {
            return Err(Error::Spec(format!(
                "parameter `{name}` does not apply to model {} (allowed: {})",
                self.model,
                Self::applicable(self.model).join(", ")
            )));
        }
        *self.slot(name).expect("applicable names are slots") = Some(value);
        Ok(())
    }

    /// Scalar parameters of a law (including optional ones).
    pub fn applicable(model: ModelKind) -> &'static [&'static str] {
        match model {
            ModelKind::Linear => &["k", "b"],
            ModelKind::Bilinear => &["k", "alpha", "x_y", "b"],
            ModelKind::Bw => &["k", "alpha", "n", "beta", "gamma", "A", "b"],
            ModelKind::Ww => &["k", "alpha", "n", "beta", "gamma", "phi", "A", "b"],
            ModelKind::Gbw => &["k", "alpha", "n", "c", "A", "b"],
        }
    }

    fn required(model: ModelKind) -> &'static [&'static str] {
        match model {
            ModelKind::Linear => &["k", "b"],
            ModelKind::Bilinear => &["k", "alpha", "x_y"],
            ModelKind::Bw => &["k", "alpha", "n", "beta", "gamma"],
            ModelKind::Ww => &["k", "alpha", "n", "beta", "gamma", "phi"],
            ModelKind::Gbw => &["k", "alpha", "n", "c"],
        }
    }

    /// Validate and build the element. The error names the parameter.
    pub fn to_element(&self) -> Result<Element> {
        let m = self.model;
        for name in SCALAR_NAMES {
            if self.get(name).is_some() && !Self::applicable(m).contains(&name) {
                return Err(Error::Spec(format!(
                    "parameter `{name}` does not apply to model {m} (allowed: {})",
                    Self::applicable(m).join(", ")
                )));
            }
        }
        if m != ModelKind::Gbw && (self.beta_vec.is_some() || self.psi.is_some()) {
            return Err(Error::Spec(format!("`beta_vec`/`psi` apply only to model gbw, not {m}")));
        }
        let req = |name: &str| {
            self.get(name).ok_or_else(|| Error::Spec(format!("missing parameter `{name}` for model {m}")))
        };
        for name in Self::required(m) {
            req(name)?;
        }
        let opt = |name: &str, default: f64| self.get(name).unwrap_or(default);
        let e = match m {
            ModelKind::Linear => Element::Linear(Linear { k: req("k")?, b: req("b")? }),
            ModelKind::Bilinear => {
                Element::Bilinear(Bilinear { k: req("k")?, alpha: req("alpha")?, x_y: req("x_y")?, b: opt("b", 0.0) })
            }
            ModelKind::Bw => Element::Bw(BoucWen {
                k: req("k")?,
                alpha: req("alpha")?,
                n: req("n")?,
                beta: req("beta")?,
                gamma: req("gamma")?,
                a: opt("A", 1.0),
                b: opt("b", 0.0),
            }),
            ModelKind::Ww => Element::Ww(WangWen {
                k: req("k")?,
                alpha: req("alpha")?,
                n: req("n")?,
                beta: req("beta")?,
                gamma: req("gamma")?,
                phi: req("phi")?,
                a: opt("A", 1.0),
                b: opt("b", 0.0),
            }),
            ModelKind::Gbw => {
                let six = |name: &str, v: &Vec<f64>| -> Result<[f64; 6]> {
                    <[f64; 6]>::try_from(v.as_slice()).map_err(|_| {
                        Error::Spec(format!("`{name}` must have 6 numbers (paper order), got {}", v.len()))
                    })
                };
                let beta_vec = match (&self.beta_vec, &self.psi) {
                    (Some(_), Some(_)) => return Err(Error::Spec("give either `beta_vec` or `psi`, not both".into())),
                    (Some(b), None) => six("beta_vec", b)?,
                    (None, Some(p)) => GeneralizedBoucWen::beta_from_psi(six("psi", p)?)?,
                    (None, None) => super::generalized::DEFAULT_BETA_VEC,
                };
                Element::Gbw(GeneralizedBoucWen {
                    k: req("k")?,
                    alpha: req("alpha")?,
                    n: req("n")?,
                    c: req("c")?,
                    beta_vec,
                    a: opt("A", 1.0),
                    b: opt("b", 0.0),
                })
            }
        };
        e.validate()?;
        Ok(e)
    }

    /// The spec of an element (every parameter written out).
    pub fn from_element(e: &Element) -> Self {
        let mut s = ElementSpec::new(e.kind());
        for (name, v) in e.params() {
            *s.slot(name).expect("param names are slots") = Some(v);
        }
        if let Element::Gbw(g) = e {
            s.beta_vec = Some(g.beta_vec.to_vec());
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_and_foreign_parameters_are_named() {
        let mut s = ElementSpec::new(ModelKind::Bilinear);
        s.k = Some(1e5);
        s.alpha = Some(0.1);
        let msg = s.to_element().unwrap_err().to_string();
        assert!(msg.contains("x_y"), "{msg}");
        s.x_y = Some(1e-3);
        s.phi = Some(1.0);
        let msg = s.to_element().unwrap_err().to_string();
        assert!(msg.contains("phi") && msg.contains("bilinear"), "{msg}");
    }

    #[test]
    fn round_trip_through_element() {
        let e = Element::Gbw(GeneralizedBoucWen::default());
        let back = ElementSpec::from_element(&e).to_element().unwrap();
        assert_eq!(e, back);
    }
}
