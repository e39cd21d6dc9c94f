//! The TOML configuration (`configs/paper.toml`, embedded in the binary as
//! the default). Every table refuses unknown keys. Units are SI and named in
//! the keys or documented here.

use super::toml_error;
use crate::calibrate::{Calibration, Objective, ParamBound};
use crate::error::{Error, Result};
use crate::fit::{FitOptions, Solver};
use crate::hysteresis::{ElementSpec, Linear, ModelKind, Param};
use crate::vehicle::Group;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The embedded default configuration: the paper's study.
pub const PAPER_TOML: &str = include_str!("../../configs/paper.toml");

/// The whole configuration file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The reference cycle and the amplitudes.
    pub reference: ReferenceCfg,
    /// The linear suspension groups.
    pub groups: Groups,
    /// Solver settings.
    pub solver: SolverCfg,
    /// Start values and bounds per law and group.
    pub calibration: BTreeMap<ModelKind, ModelCal>,
    /// Vehicle geometry and inertia.
    pub vehicle: crate::vehicle::VehicleParams,
    /// Track irregularity.
    pub track: TrackCfg,
    /// Speed profile and duration of the ride.
    pub ride: RideCfg,
    /// Time integration.
    pub integrator: IntegratorCfg,
    /// Outputs of `simulate`.
    pub output: OutputCfg,
}

/// `[track]`: the ORE B176 irregularity and its generator (the settings
/// live with the generators, in [`crate::track::TrackSettings`]).
pub type TrackCfg = crate::track::TrackSettings;

/// The config key behind a library parameter name (the speed profile's
/// and the integrator's validators name their fields, not the file's keys).
fn config_key(name: &str) -> Option<&'static str> {
    Some(match name {
        "rtol" => "[integrator] rtol",
        "atol_m" => "[integrator] atol_m",
        "h_max_s" => "[integrator] h_max_s",
        "atol_z_factor" => "[integrator] atol_z_factor",
        "rate_hz" => "[output] rate_hz",
        "v0_mps" => "[ride] v0_mps",
        "v_max_mps" => "[ride] v_max_mps",
        "t1_s" => "[ride] t1_s",
        "t2_s" => "[ride] t2_s",
        "t3_s" => "[ride] t3_s",
        "t4_s" => "[ride] t4_s",
        _ => return None,
    })
}

/// A validation error with its parameter named by its config key.
fn in_config_terms(e: Error) -> Error {
    match e {
        Error::Parameter { name, value, allowed } => {
            let name = config_key(&name).map_or(name, str::to_string);
            Error::Parameter { name, value, allowed: allowed.replace("= t1_s", "= [ride] t1_s").replace("= t2_s", "= [ride] t2_s").replace("= t3_s", "= [ride] t3_s") }
        }
        e => e,
    }
}

/// `[ride]`: the ride's duration and its speed profile (docs/model.md §5;
/// the profile's keys are the fields of [`crate::track::SpeedProfile`]:
/// `v0_mps`, `v_max_mps`, `t1_s` … `t4_s`). Every key is required and an
/// unknown one is refused, each error at its line.
#[derive(Debug, Clone)]
pub struct RideCfg {
    /// Ride duration T (s); paper 3600 s.
    pub duration_s: f64,
    /// The speed profile v(t).
    pub speed: crate::track::SpeedProfile,
}

/// The keys of `[ride]`, in order.
fn ride_keys() -> impl Iterator<Item = &'static str> {
    std::iter::once("duration_s").chain(crate::track::SpeedProfile::KEYS)
}

/// A key of `[ride]`, refused while it is read (so the error carries its line).
struct RideKey(String);

impl<'de> Deserialize<'de> for RideKey {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = RideKey;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a key of [ride]")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<RideKey, E> {
                if ride_keys().any(|k| k == v) {
                    return Ok(RideKey(v.to_string()));
                }
                // serde's own wording for a struct's unknown field
                let list: Vec<String> = ride_keys().map(|k| format!("`{k}`")).collect();
                Err(E::custom(format!("unknown field `{v}`, expected one of {}", list.join(", "))))
            }
        }
        d.deserialize_identifier(V)
    }
}

impl<'de> Deserialize<'de> for RideCfg {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = RideCfg;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("struct RideCfg")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> std::result::Result<RideCfg, A::Error> {
                let mut speed = crate::track::SpeedProfile::constant(f64::NAN);
                let mut duration = None;
                let mut seen = Vec::new();
                while let Some(RideKey(key)) = map.next_key()? {
                    if seen.contains(&key) {
                        return Err(serde::de::Error::custom(format!("duplicate field `{key}`")));
                    }
                    let v: f64 = map.next_value()?;
                    match speed.field_mut(&key) {
                        Some(f) => *f = v,
                        None => duration = Some(v),
                    }
                    seen.push(key);
                }
                if let Some(missing) = ride_keys().find(|k| !seen.iter().any(|s| s == k)) {
                    return Err(serde::de::Error::missing_field(missing));
                }
                Ok(RideCfg { duration_s: duration.unwrap_or(f64::NAN), speed })
            }
        }
        d.deserialize_map(V)
    }
}

/// `[integrator]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorCfg {
    /// `dp5` (adaptive Dormand–Prince 5(4), what ode45 is) or `rk4` (fixed step h_max_s).
    pub method: String,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance of displacements (m).
    pub atol_m: f64,
    /// Largest step (s); the step of rk4.
    pub h_max_s: f64,
    /// Absolute tolerance of z over atol_m (–); default 1.
    #[serde(default = "one")]
    pub atol_z_factor: f64,
    /// Read the smooth laws' z off their master curves (true) or integrate
    /// it (false); default true ([`crate::vehicle::SimOptions::master_curves`]).
    #[serde(default = "yes")]
    pub master_curves: bool,
}

fn one() -> f64 {
    1.0
}

fn yes() -> bool {
    true
}

/// `[output]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputCfg {
    /// Time-series rate (Hz).
    pub rate_hz: f64,
    /// Channels whose Welch PSD and dominant frequencies are reported.
    pub psd_channels: Vec<String>,
}

/// `[reference]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceCfg {
    /// Reference frequency f_ref (Hz) of W_lin = π b ω X² (assumption: 1 Hz).
    pub f_ref_hz: f64,
    /// Smallest amplitude (m); paper 0.5 mm.
    pub amplitude_min_m: f64,
    /// Largest amplitude (m); paper 12 mm.
    pub amplitude_max_m: f64,
    /// Number of equally spaced amplitudes; paper 24.
    pub amplitude_count: usize,
    /// Smallest saturation value of z a calibrated smooth law may have (m).
    pub min_saturation_m: f64,
}

/// `[groups.A]`, `[groups.B]`: the linear elements of each group.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Groups {
    /// Body–bogie (elements 1–4).
    #[serde(rename = "A")]
    pub a: LinearCfg,
    /// Bogie–wheel (elements 5–8).
    #[serde(rename = "B")]
    pub b: LinearCfg,
}

/// A linear element.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearCfg {
    /// Stiffness (N/m).
    pub k: f64,
    /// Viscous coefficient (N s/m).
    pub b: f64,
}

/// `[solver]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverCfg {
    /// `nelder-mead`, `pso` or `pso+nm`.
    pub method: Solver,
    /// `energy` or `energy+stiffness`.
    pub objective: Objective,
    /// Seed of the swarm.
    pub seed: u64,
    /// Swarm size.
    pub pso_particles: usize,
    /// Swarm iterations.
    pub pso_iterations: u64,
    /// Nelder–Mead iteration limit.
    pub nm_max_iterations: u64,
    /// Nelder–Mead cost standard-deviation tolerance.
    pub nm_sd_tolerance: f64,
    /// Nelder–Mead restarts.
    pub nm_restarts: usize,
}

/// `[calibration.<law>]`: fixed values and, per group, bounds.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelCal {
    /// Values held fixed (A, b, beta_vec or psi).
    #[serde(default)]
    pub fixed: FixedCfg,
    /// Bounds for group A: parameter name → {start, min, max}.
    #[serde(rename = "A")]
    pub group_a: BTreeMap<String, BoundCfg>,
    /// Bounds for group B.
    #[serde(rename = "B")]
    pub group_b: BTreeMap<String, BoundCfg>,
}

/// Fixed values of a law.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedCfg {
    /// A (–).
    #[serde(rename = "A")]
    pub a: Option<f64>,
    /// b (N s/m).
    pub b: Option<f64>,
    /// Shape vector (gbw), paper order.
    pub beta_vec: Option<Vec<f64>>,
    /// Phase values ψ₁…ψ₆ (gbw).
    pub psi: Option<Vec<f64>>,
}

/// `{ start, min, max }` of one parameter (SI).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundCfg {
    /// Starting point.
    pub start: f64,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

impl Config {
    /// Parse and validate; `origin` names the source in messages.
    pub fn parse(text: &str, origin: &str) -> Result<Self> {
        let cfg: Config = toml::from_str(text).map_err(|e| toml_error(origin, text, &e))?;
        cfg.validate().map_err(|e| Error::Input(format!("{origin}: {}", in_config_terms(e))))?;
        Ok(cfg)
    }

    /// The embedded paper configuration (its file is `configs/paper.toml`).
    pub fn paper() -> Self {
        Self::parse(PAPER_TOML, "configs/paper.toml (embedded)").expect("the embedded config is valid")
    }

    /// Read a file, or the embedded default when `path` is None.
    pub fn load(path: Option<&Path>) -> Result<Self> {
        match path {
            None => Ok(Self::paper()),
            Some(p) => Self::parse(&super::read_text(p)?, &p.display().to_string()),
        }
    }

    /// The amplitudes X_j (m).
    pub fn amplitudes(&self) -> Vec<f64> {
        let r = &self.reference;
        let n = r.amplitude_count;
        if n == 1 {
            return vec![r.amplitude_min_m];
        }
        (0..n).map(|j| r.amplitude_min_m + (r.amplitude_max_m - r.amplitude_min_m) * j as f64 / (n - 1) as f64).collect()
    }

    /// The linear element of a group.
    pub fn group(&self, group: Group) -> Result<Linear> {
        let g = match group {
            Group::A => &self.groups.a,
            Group::B => &self.groups.b,
        };
        Ok(Linear { k: g.k, b: g.b })
    }

    /// Solver settings (seed per calibration is derived in [`Config::calibration_seed`]).
    pub fn fit_options(&self) -> FitOptions {
        let s = &self.solver;
        FitOptions {
            solver: s.method,
            seed: s.seed,
            particles: s.pso_particles,
            pso_iterations: s.pso_iterations,
            nm_max_iterations: s.nm_max_iterations,
            nm_sd_tolerance: s.nm_sd_tolerance,
            nm_restarts: s.nm_restarts,
        }
    }

    /// The seed of one calibration: the base seed plus a fixed offset per
    /// law and group, so a single calibration reproduces its part of `all`.
    pub fn calibration_seed(base: u64, model: ModelKind, group: Group) -> u64 {
        let m = ModelKind::ALL.iter().position(|&k| k == model).unwrap_or(0) as u64;
        let g = match group {
            Group::A => 0,
            Group::B => 1,
        };
        base.wrapping_add(100 * m + g)
    }

    /// The calibration problem of a law and group.
    pub fn calibration(&self, model: ModelKind, group: Group, objective: Objective) -> Result<Calibration> {
        let table = format!("calibration.{model}");
        // bwbn with degradation and pinching off is bw: without a table of
        // its own it is calibrated on bw's
        let mc = self
            .calibration
            .get(&model)
            .or_else(|| if model == ModelKind::Bwbn { self.calibration.get(&ModelKind::Bw) } else { None })
            .ok_or_else(|| Error::Spec(format!("no [{table}] table")))?;
        let bounds = match group {
            Group::A => &mc.group_a,
            Group::B => &mc.group_b,
        };
        let mut base = ElementSpec::new(model);
        let in_table = |e: Error| Error::Spec(format!("[{table}.{group}]: {e}"));
        for (p, v) in [(Param::A, mc.fixed.a), (Param::B, mc.fixed.b)] {
            if let Some(v) = v {
                base.set(p, v).map_err(in_table)?;
            }
        }
        base.beta_vec = mc.fixed.beta_vec.clone();
        base.psi = mc.fixed.psi.clone();
        let mut free = Vec::new();
        for (name, b) in bounds {
            let param = ElementSpec::param_of(model, name).map_err(in_table)?;
            if !model.param(param).is_some_and(|l| l.calibrated) && model == ModelKind::Bwbn {
                return Err(in_table(Error::Spec(format!(
                    "`{name}` cannot be calibrated: a degrading element has no steady cycle, so no energy per cycle \
                     to match (bwbn is calibrated as bw, its degradation and pinching at 0)"
                ))));
            }
            free.push(ParamBound { name: param, start: b.start, min: b.min, max: b.max });
        }
        for p in model.calibrated() {
            if base.get(p).is_none() && !free.iter().any(|b| b.name == p) {
                return Err(Error::Spec(format!("[{table}.{group}]: missing key `{p}` (start, min, max)")));
            }
        }
        let cal = Calibration {
            model,
            group,
            reference: self.group(group)?,
            f_ref_hz: self.reference.f_ref_hz,
            amplitudes: self.amplitudes(),
            base,
            free,
            objective,
            min_saturation_m: self.reference.min_saturation_m,
        };
        cal.validate().map_err(|e| Error::Spec(format!("[{table}.{group}]: {e}")))?;
        Ok(cal)
    }

    /// The speed profile of `[ride]`.
    pub fn speed(&self) -> crate::track::SpeedProfile {
        self.ride.speed
    }

    /// Integrator settings of `[integrator]` and `[output]`.
    pub fn sim_options(&self) -> Result<crate::vehicle::SimOptions> {
        let i = &self.integrator;
        let adaptive = match i.method.as_str() {
            "dp5" => true,
            "rk4" => false,
            m => return Err(Error::Spec(format!("[integrator] method = \"{m}\": expected dp5 or rk4"))),
        };
        let o = crate::vehicle::SimOptions {
            adaptive,
            rtol: i.rtol,
            atol_m: i.atol_m,
            h_max_s: i.h_max_s,
            atol_z_factor: i.atol_z_factor,
            rate_hz: self.output.rate_hz,
            master_curves: i.master_curves,
        };
        o.validate()?;
        Ok(o)
    }

    fn validate(&self) -> Result<()> {
        self.vehicle.validate()?;
        self.track.ore()?;
        self.speed().validate()?;
        if !(self.ride.duration_s.is_finite() && self.ride.duration_s > 0.0) {
            return Err(Error::param("ride.duration_s", self.ride.duration_s, "must be finite and > 0"));
        }
        self.track.validate()?;
        self.sim_options()?;
        crate::vehicle::channels::Recorder::new(&self.output.psd_channels)?;
        let r = &self.reference;
        if !(r.f_ref_hz.is_finite() && r.f_ref_hz > 0.0) {
            return Err(Error::param("reference.f_ref_hz", r.f_ref_hz, "must be finite and > 0"));
        }
        if !(r.amplitude_min_m.is_finite() && r.amplitude_min_m > 0.0) {
            return Err(Error::param("reference.amplitude_min_m", r.amplitude_min_m, "must be finite and > 0"));
        }
        if !(r.amplitude_max_m.is_finite() && r.amplitude_max_m >= r.amplitude_min_m) {
            return Err(Error::param("reference.amplitude_max_m", r.amplitude_max_m, "must be >= amplitude_min_m"));
        }
        if r.amplitude_count == 0 {
            return Err(Error::param("reference.amplitude_count", 0.0, "must be >= 1"));
        }
        use crate::limits::{check_count, MAX_AMPLITUDES, MAX_ITERATIONS, MAX_PARTICLES, MAX_RESTARTS};
        let s = &self.solver;
        check_count("[reference] amplitude_count", r.amplitude_count as u64, MAX_AMPLITUDES as u64)?;
        check_count("[solver] pso_particles", s.pso_particles as u64, MAX_PARTICLES as u64)?;
        check_count("[solver] pso_iterations", s.pso_iterations, MAX_ITERATIONS)?;
        check_count("[solver] nm_max_iterations", s.nm_max_iterations, MAX_ITERATIONS)?;
        check_count("[solver] nm_restarts", s.nm_restarts as u64, MAX_RESTARTS as u64)?;
        for g in Group::ALL {
            self.group(g)?.validate().map_err(|e| Error::Spec(format!("[groups.{g}]: {e}")))?;
        }
        self.fit_options().validate().map_err(|e| Error::Spec(format!("[solver]: {e}")))?;
        for &model in self.calibration.keys() {
            for g in Group::ALL {
                self.calibration(model, g, self.solver.objective)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_config_parses_with_24_paper_amplitudes() {
        let c = Config::paper();
        let a = c.amplitudes();
        assert_eq!(a.len(), 24);
        assert!((a[0] - 0.5e-3).abs() < 1e-15 && (a[23] - 12e-3).abs() < 1e-15);
        assert!((a[1] - 1.0e-3).abs() < 1e-15);
    }

    #[test]
    fn unknown_key_is_reported_with_its_line() {
        let text = PAPER_TOML.replacen("[reference]", "[reference]\nfoo = 1", 1);
        let msg = Config::parse(&text, "x.toml").unwrap_err().to_string();
        assert!(msg.starts_with("x.toml: line ") && msg.contains("foo"), "{msg}");
        assert!(!msg.contains('\n'));
    }
}
