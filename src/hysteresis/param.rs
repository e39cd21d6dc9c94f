//! The parameter registry: every scalar parameter of every law, declared once.
//!
//! A [`Param`] is a typed name. Its [`ParamInfo`] gives the file key, the
//! symbol, the SI unit, the unit people read, the physical range (which
//! every law's `validate` checks, with the message it prints), the default
//! search bounds of identification and the class that scales it in the
//! uncertainty analysis. Each law declares which parameters it has in a
//! [`LawParam`] table beside its equations (`PARAMS` in `linear.rs`,
//! `bilinear.rs`, …): required or defaulted, calibrated by the paper's
//! energy calibration (docs/model.md §2), and whether it is a damage
//! parameter with its default bounds when a response is identified
//! (docs/model.md §5). Validation, `params()`, the TOML and JSON form of an
//! [`ElementSpec`](super::ElementSpec), the calibration and identification
//! search spaces, interval clipping and display in units all read these
//! tables; nothing else spells a parameter's name (docs/decisions.md,
//! "Parameter names").

use crate::error::{Error, Result};
use std::fmt;

/// A scalar parameter of a law (SI inside; units in [`ParamInfo`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Param {
    /// Stiffness k (N/m).
    K,
    /// Viscous coefficient b (N s/m).
    B,
    /// Stiffness ratio α (–).
    Alpha,
    /// Yield displacement x_y (m), bilinear.
    XY,
    /// Sharpness exponent n (–).
    N,
    /// β (m⁻ⁿ), Bouc–Wen and Wang–Wen.
    Beta,
    /// γ (m⁻ⁿ), Bouc–Wen and Wang–Wen.
    Gamma,
    /// φ (m⁻ⁿ), Wang–Wen asymmetry.
    Phi,
    /// Shape scale c (m⁻ⁿ), generalised Bouc–Wen.
    C,
    /// A (–).
    A,
    /// Phase value ψᵢ (m⁻ⁿ, i = 1…6) of the generalised Bouc–Wen law, as
    /// identification reports its shape (docs/model.md §1).
    Psi(u8),
    /// Degradation of A with dissipated energy, δ_A (1/J), bwbn.
    DeltaA,
    /// Strength degradation δ_ν (1/J), bwbn.
    DeltaNu,
    /// Stiffness degradation δ_η (1/J), bwbn.
    DeltaEta,
    /// Pinching severity ζ_s (–, in [0, 1)), bwbn.
    ZetaS,
    /// Rate of the pinching's onset p (1/J), bwbn.
    P,
    /// Where the pinch sits, a fraction of z_u, q (–), bwbn.
    Q,
    /// Width of the pinch ψ_p (m), bwbn.
    PsiP,
    /// Growth of the pinch's width δ_ψ (m/J), bwbn.
    DeltaPsi,
    /// Pinch width scale λ (–), bwbn.
    Lambda,
}

/// How a parameter scales: the uncertainty analysis measures each column on
/// its class's scale (`identify::uncertainty`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// A stiffness (k).
    Stiffness,
    /// A viscous coefficient (b).
    Viscous,
    /// A ratio in [0, 1] (α).
    Ratio,
    /// A length (x_y).
    Length,
    /// An exponent (n).
    Exponent,
    /// A shape value of z's rate law (β, γ, φ, ψᵢ): measured on the loop's
    /// scale, the largest of them.
    Shape,
    /// The scale c of β⃗.
    ShapeScale,
    /// The amplitude A of ż.
    Amplitude,
    /// A rate per joule of dissipated energy (δ_A, δ_ν, δ_η, p, δ_ψ): on
    /// its own scale, and at 0 on the scale of the fit's other rates.
    PerEnergy,
    /// A dimensionless pinching value of order 1 (ζ_s, q, λ).
    Pinch,
}

/// Default search bounds for a parameter of a healthy element whose value
/// is `s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Search {
    /// A fixed interval.
    Within(f64, f64),
    /// [s/f, f s] (sign-aware; 0 gives ± the larger of |β|, |γ| and 1).
    Factor(f64),
    /// s ± the larger of |β|, |γ|, |s| and 1.
    Wide,
    /// [−|β|, |β|].
    SymmetricBeta,
    /// [s/10, 10 s]; from 0, [0, 0.01 s × k].
    Viscous,
    /// Never searched (A: redundant, docs/model.md §1); `--free` refuses it.
    Held,
}

impl fmt::Display for Search {
    /// The rule as the docs write it, for a healthy value s.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Search::Within(lo, hi) => write!(f, "[{lo}, {hi}]"),
            Search::Factor(k) => write!(f, "[s/{k}, {k} s]"),
            Search::Wide => f.write_str("s ± max(|β|, |γ|, |s|, 1)"),
            Search::SymmetricBeta => f.write_str("[−|β|, |β|]"),
            Search::Viscous => f.write_str("[s/10, 10 s]; from 0, [0, 0.01 k]"),
            Search::Held => f.write_str("never searched"),
        }
    }
}

/// The physical range of a parameter: lo < v ≤ hi (lo ≤ v when
/// `lo_closed`); the unit is printed after the interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: f64,
    /// Whether `lo` itself is allowed.
    pub lo_closed: bool,
    /// Upper end (inclusive when finite).
    pub hi: f64,
    /// Unit of the message ("" for none).
    pub unit: &'static str,
}

impl Range {
    /// Any finite value.
    pub const FINITE: Range = Range { lo: f64::NEG_INFINITY, lo_closed: true, hi: f64::INFINITY, unit: "" };

    /// Whether `v` lies in the range (NaN and ±∞ never do).
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && (if self.lo_closed { v >= self.lo } else { v > self.lo }) && v <= self.hi
    }

    /// What the range allows, as an error message says it ("must lie in
    /// (0, 1e12] N/m", "must be finite and > 0", "must be finite").
    pub fn allowed(&self) -> String {
        let op = if self.lo_closed { ">=" } else { ">" };
        if self.lo == f64::NEG_INFINITY && self.hi == f64::INFINITY {
            "must be finite".into()
        } else if self.hi == f64::INFINITY {
            format!("must be finite and {op} {}", self.lo)
        } else {
            let open = if self.lo_closed { "[" } else { "(" };
            let h = if self.hi >= 1e6 { format!("{:e}", self.hi) } else { format!("{}", self.hi) };
            format!("must lie in {open}{}, {h}] {}", self.lo, self.unit).trim_end().to_string()
        }
    }

    /// The range as an interval (`(0, 1e12] N/m`, `(0, ∞)`, `ℝ`).
    pub fn interval(&self) -> String {
        if self.lo == f64::NEG_INFINITY && self.hi == f64::INFINITY {
            return "any finite value".into();
        }
        let open = if self.lo_closed { "[" } else { "(" };
        let h = if self.hi == f64::INFINITY {
            "∞)".to_string()
        } else if self.hi >= 1e6 {
            format!("{:e}]", self.hi)
        } else {
            format!("{}]", self.hi)
        };
        format!("{open}{}, {h} {}", self.lo, self.unit).trim_end().to_string()
    }

    /// Ok, or an error naming `name`, the value and [`allowed`](Self::allowed).
    pub fn check(&self, name: &str, v: f64) -> Result<()> {
        if self.contains(v) {
            Ok(())
        } else {
            Err(Error::param(name, v, self.allowed()))
        }
    }
}

/// Everything hysfit knows of a parameter.
#[derive(Debug, Clone, Copy)]
pub struct ParamInfo {
    /// Key in element files, configs, `--free` and JSON (`alpha`, `x_y`).
    pub name: &'static str,
    /// Symbol in docs and plots (`α`).
    pub symbol: &'static str,
    /// SI unit (`N/m`; `–` for none).
    pub unit: &'static str,
    /// Unit shown to people (`kN/m`); "" for none.
    pub display_unit: &'static str,
    /// SI value → displayed value.
    pub to_display: fn(f64) -> f64,
    /// Displayed in scientific notation (else fixed).
    pub scientific: bool,
    /// Digits after the point.
    pub digits: usize,
    /// Physical range.
    pub range: Range,
    /// Default bounds of an identification search.
    pub search: Search,
    /// Scaling class.
    pub class: Class,
}

/// Largest stiffness an element may have (N/m): 10¹² N/m, a hundred times
/// a steel bar of 1 m² over 1 m; beyond it a number is a typo.
pub const MAX_STIFFNESS: f64 = 1e12;
/// Largest viscous coefficient b (N s/m).
pub const MAX_DAMPING: f64 = 1e12;
/// Largest exponent n of the smooth laws (–): |z|ⁿ for n beyond it is a
/// step (and overflows for |z| > 1 in the law's units).
pub const MAX_EXPONENT: f64 = 20.0;
/// Largest bilinear yield displacement x_y (m), the record's range.
pub const MAX_YIELD: f64 = 10.0;

const fn info(
    name: &'static str,
    symbol: &'static str,
    unit: &'static str,
    range: Range,
    search: Search,
    class: Class,
) -> ParamInfo {
    ParamInfo {
        name,
        symbol,
        unit,
        display_unit: "",
        to_display: same,
        scientific: false,
        digits: 5,
        range,
        search,
        class,
    }
}

fn same(v: f64) -> f64 {
    v
}

const SHAPE_RANGE: Range = Range::FINITE;

const K: ParamInfo = ParamInfo {
    display_unit: "kN/m",
    to_display: |v| v / 1e3,
    digits: 4,
    ..info("k", "k", "N/m", Range { lo: 0.0, lo_closed: false, hi: MAX_STIFFNESS, unit: "N/m" }, Search::Factor(4.0), Class::Stiffness)
};
const B: ParamInfo = ParamInfo {
    display_unit: "kN s/m",
    to_display: |v| v / 1e3,
    digits: 4,
    ..info("b", "b", "N s/m", Range { lo: 0.0, lo_closed: true, hi: MAX_DAMPING, unit: "N s/m" }, Search::Viscous, Class::Viscous)
};
const ALPHA: ParamInfo =
    info("alpha", "α", "–", Range { lo: 0.0, lo_closed: true, hi: 1.0, unit: "" }, Search::Within(0.0, 1.0), Class::Ratio);
const XY: ParamInfo = ParamInfo {
    display_unit: "mm",
    to_display: |v| v * 1e3,
    digits: 4,
    ..info("x_y", "x_y", "m", Range { lo: 0.0, lo_closed: false, hi: MAX_YIELD, unit: "m" }, Search::Factor(10.0), Class::Length)
};
const N: ParamInfo = info(
    "n",
    "n",
    "–",
    Range { lo: 0.0, lo_closed: false, hi: MAX_EXPONENT, unit: "(dimensionless)" },
    Search::Factor(4.0),
    Class::Exponent,
);
const fn shape(name: &'static str, symbol: &'static str, search: Search, class: Class) -> ParamInfo {
    ParamInfo { display_unit: "m^-n", scientific: true, ..info(name, symbol, "m^-n", SHAPE_RANGE, search, class) }
}
const BETA: ParamInfo = shape("beta", "β", Search::Factor(10.0), Class::Shape);
const GAMMA: ParamInfo = shape("gamma", "γ", Search::Wide, Class::Shape);
const PHI: ParamInfo = shape("phi", "φ", Search::Wide, Class::Shape);
const C: ParamInfo = shape("c", "c", Search::Factor(10.0), Class::ShapeScale);
const A: ParamInfo =
    info("A", "A", "–", Range { lo: 0.0, lo_closed: false, hi: f64::INFINITY, unit: "" }, Search::Held, Class::Amplitude);
// Search bounds of the degradation and pinching values, for a suspension
// element that dissipates of the order of 1 J a cycle (k ~ 10⁵–10⁶ N/m at
// millimetres): δ = 10⁻² /J raises ν tenfold after about 1 000 cycles.
const fn per_energy(name: &'static str, symbol: &'static str, unit: &'static str, hi: f64) -> ParamInfo {
    ParamInfo {
        display_unit: unit,
        scientific: true,
        digits: 4,
        ..info(name, symbol, unit, Range { lo: 0.0, lo_closed: true, hi: f64::INFINITY, unit }, Search::Within(0.0, hi), Class::PerEnergy)
    }
}
const DELTA_A: ParamInfo = per_energy("delta_A", "δ_A", "1/J", 1e-2);
const DELTA_NU: ParamInfo = per_energy("delta_nu", "δ_ν", "1/J", 1e-2);
const DELTA_ETA: ParamInfo = per_energy("delta_eta", "δ_η", "1/J", 1e-2);
const P: ParamInfo = per_energy("p", "p", "1/J", 10.0);
const DELTA_PSI: ParamInfo = per_energy("delta_psi", "δ_ψ", "m/J", 1e-3);
const ZETA_S: ParamInfo = info(
    "zeta_s",
    "ζ_s",
    "–",
    Range { lo: 0.0, lo_closed: true, hi: MAX_PINCH, unit: "" },
    Search::Within(0.0, 0.99),
    Class::Pinch,
);
const Q: ParamInfo = info("q", "q", "–", Range::FINITE, Search::Within(0.0, 1.0), Class::Pinch);
const LAMBDA: ParamInfo = info(
    "lambda",
    "λ",
    "–",
    Range { lo: 0.0, lo_closed: true, hi: f64::INFINITY, unit: "" },
    Search::Within(0.0, 1.0),
    Class::Pinch,
);
const PSI_P: ParamInfo = ParamInfo {
    display_unit: "mm",
    to_display: |v| v * 1e3,
    digits: 4,
    ..info("psi_p", "ψ_p", "m", Range { lo: 0.0, lo_closed: true, hi: MAX_YIELD, unit: "m" }, Search::Within(0.0, 1e-2), Class::Length)
};
/// Largest pinching severity ζ_s (–): h = 1 − ζ₁ e^(…) must stay > 0, so
/// ζ_s < 1; 0.999 leaves z a finite rate through the pinch.
pub const MAX_PINCH: f64 = 0.999;
const PSI_NAMES: [&str; 6] = ["psi_1", "psi_2", "psi_3", "psi_4", "psi_5", "psi_6"];
const PSI_SYMBOLS: [&str; 6] = ["ψ₁", "ψ₂", "ψ₃", "ψ₄", "ψ₅", "ψ₆"];
const PSI: [ParamInfo; 6] = {
    let mut out = [shape("", "", Search::Factor(10.0), Class::Shape); 6];
    let mut i = 0;
    while i < 6 {
        out[i] = ParamInfo { name: PSI_NAMES[i], symbol: PSI_SYMBOLS[i], digits: 4, scientific: false, ..out[i] };
        i += 1;
    }
    out
};

impl Param {
    /// The scalar parameters an element file may hold, in file order.
    pub const SCALARS: [Param; 19] = [
        Param::K,
        Param::B,
        Param::Alpha,
        Param::XY,
        Param::N,
        Param::Beta,
        Param::Gamma,
        Param::Phi,
        Param::C,
        Param::A,
        Param::DeltaA,
        Param::DeltaNu,
        Param::DeltaEta,
        Param::ZetaS,
        Param::P,
        Param::Q,
        Param::PsiP,
        Param::DeltaPsi,
        Param::Lambda,
    ];

    /// The six phase values ψ₁…ψ₆.
    pub const PSI: [Param; 6] = [Param::Psi(1), Param::Psi(2), Param::Psi(3), Param::Psi(4), Param::Psi(5), Param::Psi(6)];

    /// Its descriptor.
    pub fn info(self) -> &'static ParamInfo {
        match self {
            Param::K => &K,
            Param::B => &B,
            Param::Alpha => &ALPHA,
            Param::XY => &XY,
            Param::N => &N,
            Param::Beta => &BETA,
            Param::Gamma => &GAMMA,
            Param::Phi => &PHI,
            Param::C => &C,
            Param::A => &A,
            Param::Psi(i) => &PSI[(i as usize).clamp(1, 6) - 1],
            Param::DeltaA => &DELTA_A,
            Param::DeltaNu => &DELTA_NU,
            Param::DeltaEta => &DELTA_ETA,
            Param::ZetaS => &ZETA_S,
            Param::P => &P,
            Param::Q => &Q,
            Param::PsiP => &PSI_P,
            Param::DeltaPsi => &DELTA_PSI,
            Param::Lambda => &LAMBDA,
        }
    }

    /// Key in files and JSON (`alpha`, `psi_3`).
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// The parameter of a key, if any.
    pub fn from_name(name: &str) -> Option<Param> {
        Param::SCALARS.into_iter().chain(Param::PSI).find(|p| p.name() == name)
    }

    /// Check `v` against the physical range; the error names the parameter.
    pub fn check(self, v: f64) -> Result<()> {
        self.info().range.check(self.name(), v)
    }

    /// The value in the unit people read (`219.9000 kN/m`).
    pub fn show(self, v: f64) -> String {
        let i = self.info();
        let unit = if i.display_unit.is_empty() { String::new() } else { format!(" {}", i.display_unit) };
        format!("{}{unit}", fmt_num((i.to_display)(v), i.scientific, i.digits))
    }

    /// Name and value in the unit people read (`k = 219.9000 kN/m`).
    pub fn show_named(self, v: f64) -> String {
        format!("{} = {}", self.name(), self.show(v))
    }

    /// An interval in the unit people read (`[215.3000, 224.1000] kN/m`).
    pub fn show_interval(self, lo: f64, hi: f64) -> String {
        let i = self.info();
        let unit = if i.display_unit.is_empty() { String::new() } else { format!(" {}", i.display_unit) };
        let f = |v: f64| fmt_num((i.to_display)(v), i.scientific, i.digits);
        format!("[{}, {}]{unit}", f(lo), f(hi))
    }

    /// Default search bounds (min, max) around a healthy value `s` under
    /// `rule`; `beta`, `gamma` and `k` are the healthy element's (0 where
    /// the law has none).
    pub fn bounds(rule: Search, s: f64, beta: f64, gamma: f64, k: f64) -> (f64, f64) {
        let wide = beta.abs().max(gamma.abs()).max(s.abs()).max(1.0);
        match rule {
            Search::Within(lo, hi) => (lo, hi),
            Search::Held => (s, s),
            Search::Wide => (s - wide, s + wide),
            Search::SymmetricBeta => (-beta.abs(), beta.abs()),
            Search::Viscous if s == 0.0 => (0.0, 0.01 * k),
            Search::Viscous => (0.1 * s, 10.0 * s),
            // s × (1/f), so that f = 10 gives exactly 0.1 s
            Search::Factor(f) if s > 0.0 => (s * f.recip(), f * s),
            Search::Factor(f) if s < 0.0 => (f * s, s * f.recip()),
            Search::Factor(_) => (-wide, wide),
        }
    }
}

fn fmt_num(v: f64, scientific: bool, digits: usize) -> String {
    if scientific {
        format!("{v:.digits$e}")
    } else {
        format!("{v:.digits$}")
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Names of `params`, comma separated.
pub fn names(params: &[Param]) -> String {
    params.iter().map(|p| p.name()).collect::<Vec<_>>().join(", ")
}

/// Whether an identification frees a parameter by default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Free {
    /// Held at the healthy value.
    No,
    /// Free, within its [`ParamInfo::search`] bounds.
    Yes,
    /// A damage parameter, free within these bounds (docs/model.md §5).
    Damage(Search),
}

/// One parameter of one law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawParam {
    /// Which parameter.
    pub param: Param,
    /// Value when a file leaves it out; None: required.
    pub default: Option<f64>,
    /// Searched by the paper's energy calibration (docs/model.md §2).
    pub calibrated: bool,
    /// Freed by default when a response is identified.
    pub free: Free,
}

impl LawParam {
    /// A required parameter, not calibrated, held in identification.
    pub const fn required(param: Param) -> Self {
        LawParam { param, default: None, calibrated: false, free: Free::No }
    }
    /// An optional parameter with its default.
    pub const fn optional(param: Param, default: f64) -> Self {
        LawParam { param, default: Some(default), calibrated: false, free: Free::No }
    }
    /// Searched by the calibration.
    pub const fn calibrated(self) -> Self {
        LawParam { calibrated: true, ..self }
    }
    /// Freed by default in a response identification.
    pub const fn free(self) -> Self {
        LawParam { free: Free::Yes, ..self }
    }
    /// A damage parameter with its default identification bounds.
    pub const fn damage(self, bounds: Search) -> Self {
        LawParam { free: Free::Damage(bounds), ..self }
    }
    /// Whether it is a damage parameter.
    pub fn is_damage(&self) -> bool {
        matches!(self.free, Free::Damage(_))
    }
}

/// Check each parameter of a law's table against its physical range; the
/// error names the first that is out.
pub fn check_all(params: &[LawParam], get: impl Fn(Param) -> f64) -> Result<()> {
    params.iter().try_for_each(|l| l.param.check(get(l.param)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_are_unique() {
        let all: Vec<Param> = Param::SCALARS.into_iter().chain(Param::PSI).collect();
        for p in &all {
            assert_eq!(Param::from_name(p.name()), Some(*p));
        }
        let mut names: Vec<&str> = all.iter().map(|p| p.name()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), all.len());
        assert_eq!(Param::from_name("psi_7"), None);
    }

    #[test]
    fn range_messages_name_the_interval() {
        assert_eq!(Param::K.info().range.allowed(), "must lie in (0, 1e12] N/m");
        assert_eq!(Param::Alpha.info().range.allowed(), "must lie in [0, 1]");
        assert_eq!(Param::A.info().range.allowed(), "must be finite and > 0");
        assert_eq!(Param::Beta.info().range.allowed(), "must be finite");
        assert!(Param::B.check(0.0).is_ok() && Param::K.check(0.0).is_err() && Param::N.check(f64::NAN).is_err());
        let e = Param::Alpha.check(1.5).unwrap_err().to_string();
        assert!(e.contains("alpha") && e.contains("1.5"), "{e}");
    }

    #[test]
    fn display_in_people_units() {
        assert_eq!(Param::K.show(219_900.0), "219.9000 kN/m");
        assert_eq!(Param::XY.show(2e-3), "2.0000 mm");
        assert_eq!(Param::Beta.show(250.0), "2.50000e2 m^-n");
        assert_eq!(Param::Psi(3).show(-1.5), "-1.5000 m^-n");
        assert_eq!(Param::Alpha.show(0.2), "0.20000");
        assert_eq!(Param::K.show_named(1.5e5), "k = 150.0000 kN/m");
        assert_eq!(Param::K.show_interval(1e3, 2e3), "[1.0000, 2.0000] kN/m");
    }

    #[test]
    fn search_rules() {
        assert_eq!(Param::bounds(Search::Factor(4.0), 100.0, 0.0, 0.0, 0.0), (25.0, 400.0));
        assert_eq!(Param::bounds(Search::Factor(10.0), -5.0, 0.0, 0.0, 0.0), (-50.0, -0.5));
        assert_eq!(Param::bounds(Search::Wide, 1.0, 300.0, -20.0, 0.0), (-299.0, 301.0));
        assert_eq!(Param::bounds(Search::SymmetricBeta, 7.0, -300.0, 0.0, 0.0), (-300.0, 300.0));
        assert_eq!(Param::bounds(Search::Viscous, 0.0, 0.0, 0.0, 2e5), (0.0, 2e3));
    }
}
