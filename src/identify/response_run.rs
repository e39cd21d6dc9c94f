//! The response pipeline of `hysfit identify --response` (docs/model.md §7):
//! from a measured ride response and the set-up of its ride to the element
//! fits, the best of them by BIC, and what to warn about. The command line
//! maps its flags to a [`Target`] and [`FitOptions`], calls
//! [`identify_from_ride`], and prints the [`ResponseReport`].
//!
//! Nothing here prints: progress is reported through a callback, called
//! with each element fit as it finishes.

use super::response::{
    default_free, free_named, identify_element, locate_with, best_by_bic, ElementFit, Response, RideSetup, Screening,
    MIN_EXPLAINED, NOTHING_TO_EXPLAIN,
};
use crate::error::{Error, Result};
use crate::fit::FitOptions;
use crate::hysteresis::{Element, ModelKind};
use crate::track::{Profile, SpeedProfile};
use crate::vehicle::excitation::TrackExcitation;
use crate::vehicle::{Group, SimOptions, Vehicle, VehicleParams};
use rayon::prelude::*;
use std::collections::BTreeMap;

/// Each group's element of each law (as [`crate::study::group_laws`]
/// returns them): the candidates a response fit starts from.
pub type GroupLaws = BTreeMap<(ModelKind, Group), Element>;

/// What to identify from a response.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// Find the element that differs from the healthy vehicle
    /// ([`super::response::locate`]), fitting the `refine` best screened
    /// elements in full (1–8; the command line uses 2).
    Locate {
        /// Elements fitted in full after the screening.
        refine: usize,
    },
    /// Fit one element for each of `laws`, each from its group's element of
    /// that law in the [`GroupLaws`].
    Element {
        /// Element index, 0-based (0–7).
        index: usize,
        /// Laws tried (at least one), fitted in parallel.
        laws: Vec<ModelKind>,
        /// Parameters to fit ([`free_named`]); None: the law's damage
        /// parameters ([`default_free`]).
        free: Option<Vec<String>>,
    },
}

/// What [`identify_from_ride`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseReport {
    /// The fits: with [`Target::Locate`] the refined elements, best
    /// (lowest misfit) first; with [`Target::Element`] one per law, in the
    /// order of `laws`.
    pub fits: Vec<ElementFit>,
    /// Index in `fits` of the chosen fit: the lowest BIC
    /// ([`ElementFit::bic`]; the first of equals).
    pub best: usize,
    /// With [`Target::Locate`]: every element's screening, best first.
    pub screening: Option<Vec<Screening>>,
}

impl ResponseReport {
    /// The chosen fit.
    pub fn chosen(&self) -> &ElementFit {
        &self.fits[self.best]
    }

    /// Whether every fit met its tolerance.
    pub fn converged(&self) -> bool {
        self.fits.iter().all(|f| f.converged)
    }

    /// Whether the chosen fit can be trusted ([`crate::fit::trusted`]: at
    /// least two starts reached its misfit).
    pub fn trusted(&self) -> bool {
        let c = self.chosen();
        crate::fit::trusted(c.starts, c.starts_agreeing)
    }

    /// Whether the chosen fit explains too little of a healthy misfit that
    /// there was to explain (J₀ > [`NOTHING_TO_EXPLAIN`] and 1 − J/J₀ <
    /// [`MIN_EXPLAINED`]): the healthy law, the track or the configuration
    /// may not be the ride's.
    pub fn weakly_explained(&self) -> bool {
        let c = self.chosen();
        c.healthy_misfit > NOTHING_TO_EXPLAIN && c.explained() < MIN_EXPLAINED
    }
}

impl<'a> RideSetup<'a> {
    /// The healthy vehicle of `params` with each element its group's `law`
    /// from `groups`, on `profile` at `speed` with integrator `opts`.
    /// An error when `groups` lacks the law for a group.
    pub fn healthy(
        params: VehicleParams,
        groups: &GroupLaws,
        law: ModelKind,
        profile: &'a Profile,
        speed: SpeedProfile,
        opts: SimOptions,
    ) -> Result<RideSetup<'a>> {
        for g in Group::ALL {
            group_element(groups, law, g)?;
        }
        let elements: [Element; 8] = std::array::from_fn(|i| groups[&(law, Vehicle::group_of(i))].clone());
        Ok(RideSetup { vehicle: Vehicle { params, elements }, profile, speed, opts })
    }
}

/// The element of law `law` for group `g`, or an error naming them.
fn group_element(groups: &GroupLaws, law: ModelKind, g: Group) -> Result<&Element> {
    groups.get(&(law, g)).ok_or_else(|| Error::Input(format!("no {law} element for group {g}")))
}

/// How a response's time base compares with a configuration's rides.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TimeBase {
    /// The sampling rate differs from the rides' output rate by more than
    /// 10⁻⁶ of it.
    pub rate_differs: bool,
    /// The response lasts longer than the rides (beyond 10⁻⁹ of their
    /// duration).
    pub longer: bool,
}

impl TimeBase {
    /// The check of `response` against rides recorded at `rate_hz` (Hz)
    /// for `duration_s` (s): a response from another ride fits badly and
    /// says little.
    pub fn of(response: &Response, rate_hz: f64, duration_s: f64) -> TimeBase {
        TimeBase {
            rate_differs: (response.rate_hz / rate_hz - 1.0).abs() > 1e-6,
            longer: response.duration_s() > duration_s * (1.0 + 1e-9),
        }
    }
}

/// Refuse a measured track `profile` too short for the ride of `response`
/// (its duration plus half a sample, as [`RideSetup::channels`] rides) at
/// `speed` with `wheelbase` (m).
pub fn check_track_covers(profile: &Profile, speed: SpeedProfile, wheelbase: f64, response: &Response) -> Result<()> {
    let duration = response.duration_s() + 0.5 / response.rate_hz;
    TrackExcitation::new(profile, speed, wheelbase, duration).map(|_| ())
}

/// The fit options of a response fit from the command line's `base`: each
/// start polished by Nelder–Mead (after Levenberg–Marquardt, or the solver
/// given) at most 100 iterations, no restart, simplex tolerance 10⁻⁶. The
/// ride's output carries numerical noise at the 10⁻⁴ level, which a
/// derivative-free polish tolerates; costs are relative to the healthy
/// misfit, and 10⁻⁶ of it is far below any measurement's noise.
pub fn response_fit_options(base: FitOptions) -> FitOptions {
    FitOptions { nm_max_iterations: 100, nm_restarts: 0, nm_sd_tolerance: 1e-6, ..base }
}

/// Identify `target` of the ride `setup` (the healthy vehicle) from its
/// measured `response`: locate the differing element, or fit one element
/// for each law from its group's element in `groups` (the laws in
/// parallel). The chosen fit is the lowest BIC; an error (not converged)
/// when its parameters or misfit are not finite. `on_fit` is called with
/// each fit as it finishes, from the thread that ran it.
pub fn identify_from_ride(
    setup: &RideSetup,
    groups: &GroupLaws,
    response: &Response,
    target: &Target,
    opts: &FitOptions,
    on_fit: &(dyn Fn(&ElementFit) + Sync),
) -> Result<ResponseReport> {
    let (fits, screening) = match target {
        Target::Locate { refine } => {
            let loc = locate_with(setup, response, *refine, opts, on_fit)?;
            (loc.fits, Some(loc.screening))
        }
        Target::Element { index, laws, free } => {
            if *index >= 8 {
                return Err(Error::param("element", (*index + 1) as f64, "must be 1..8"));
            }
            let fits = laws
                .par_iter()
                .map(|&m| -> Result<ElementFit> {
                    let base = group_element(groups, m, Vehicle::group_of(*index))?.clone();
                    let free = match free {
                        Some(names) => free_named(&base, names)?,
                        None => default_free(&base),
                    };
                    identify_element(setup, response, *index, &base, free, opts).inspect(|f| on_fit(f))
                })
                .collect::<Result<Vec<_>>>()?;
            (fits, None)
        }
    };
    let best = best_by_bic(&fits, response).ok_or_else(|| Error::Input("no element was fitted".into()))?;
    fits[best].check_finite()?;
    Ok(ResponseReport { fits, best, screening })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::Linear;
    use crate::io::config::Config;
    use crate::vehicle::channels::channel_names;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn linear_groups(cfg: &Config) -> GroupLaws {
        Group::ALL.iter().map(|&g| ((ModelKind::Linear, g), Element::Linear(cfg.group(g).unwrap()))).collect()
    }

    fn fit(misfit: f64, healthy: f64, starts: usize, agreeing: usize) -> ElementFit {
        ElementFit {
            element: 1,
            identified: Element::Linear(Linear { k: 1.0, b: 0.0 }),
            params: Vec::new(),
            misfit,
            healthy_misfit: healthy,
            evaluations: 1,
            converged: true,
            starts,
            starts_agreeing: agreeing,
        }
    }

    #[test]
    fn the_report_warns_of_weak_explanations_and_untrusted_fits() {
        let r = ResponseReport { fits: vec![fit(0.6, 1.0, 3, 1), fit(0.1, 1.0, 2, 2)], best: 0, screening: None };
        assert!(r.weakly_explained() && !r.trusted() && r.converged());
        let r = ResponseReport { best: 1, ..r };
        assert!(!r.weakly_explained() && r.trusted());
        // nothing to explain: a healthy misfit at the integrator's noise
        let r = ResponseReport { fits: vec![fit(1e-9, 2e-9, 2, 2)], best: 0, screening: None };
        assert!(!r.weakly_explained());
    }

    #[test]
    fn response_fit_options_keep_the_solver_and_seed() {
        let base = FitOptions { seed: 7, solver: crate::fit::Solver::NelderMead, ..Default::default() };
        let o = response_fit_options(base.clone());
        assert_eq!((o.seed, o.solver, o.nm_max_iterations, o.nm_restarts, o.nm_sd_tolerance), (7, base.solver, 100, 0, 1e-6));
        assert_eq!(o.particles, base.particles);
    }

    /// A 2 s response of the paper vehicle with element 3 made 20 % stiffer.
    fn stiffer_third<'a>(cfg: &Config, profile: &'a Profile) -> (RideSetup<'a>, Response, f64) {
        let groups = linear_groups(cfg);
        let setup = RideSetup::healthy(cfg.vehicle, &groups, ModelKind::Linear, profile, cfg.speed(), cfg.sim_options().unwrap()).unwrap();
        let Element::Linear(l) = setup.vehicle.elements[2].clone() else { panic!("linear") };
        let worn = Element::Linear(Linear { k: 1.2 * l.k, b: l.b });
        let rate = cfg.output.rate_hz;
        let time: Vec<f64> = (0..=200).map(|i| i as f64 / rate).collect();
        let names = ["y_C_m", "theta_C_rad", "y_1_m", "phi_1_rad"];
        assert!(names.iter().all(|n| channel_names().iter().any(|c| c == n)));
        let dummy: Vec<(String, Vec<f64>)> =
            names.iter().map(|n| (n.to_string(), time.iter().map(|t| t.sin() + 2.0).collect())).collect();
        let shape = Response::new(&time, dummy).unwrap();
        let sim = setup.channels(&shape, Some((2, &worn))).unwrap();
        let response = Response::new(&time, names.iter().map(|n| n.to_string()).zip(sim).collect()).unwrap();
        let k_true = 1.2 * l.k;
        (setup, response, k_true)
    }

    #[test]
    fn one_element_is_fitted_and_reported_through_the_callback() {
        let cfg = Config::load(None).unwrap();
        let profile = cfg.track.generate(cfg.vehicle.wheelbase(), &cfg.speed(), 2.0).unwrap();
        let (setup, response, k_true) = stiffer_third(&cfg, &profile);
        let groups = linear_groups(&cfg);
        let target = Target::Element { index: 2, laws: vec![ModelKind::Linear], free: Some(vec!["k".into()]) };
        let seen = AtomicUsize::new(0);
        let opts = response_fit_options(FitOptions { solver: crate::fit::Solver::Lm, ..Default::default() });
        let r = identify_from_ride(&setup, &groups, &response, &target, &opts, &|f| {
            assert_eq!(f.element, 3);
            seen.fetch_add(1, Ordering::Relaxed);
        })
        .unwrap();
        assert_eq!((seen.load(Ordering::Relaxed), r.fits.len(), r.best), (1, 1, 0));
        let k = r.chosen().params[0].value;
        assert!((k / k_true - 1.0).abs() < 1e-3, "k = {k}, truth {k_true}");
        assert!(r.chosen().explained() > 0.99 && !r.weakly_explained() && r.screening.is_none());
        // a law the groups lack is refused before any ride
        let target = Target::Element { index: 2, laws: vec![ModelKind::Bw], free: None };
        let msg = identify_from_ride(&setup, &groups, &response, &target, &opts, &|_| {}).unwrap_err().to_string();
        assert!(msg.contains("no bw element for group"), "{msg}");
        let target = Target::Element { index: 8, laws: vec![ModelKind::Linear], free: None };
        assert!(identify_from_ride(&setup, &groups, &response, &target, &opts, &|_| {}).is_err());
    }

    #[test]
    fn the_time_base_and_the_track_are_checked_against_the_response() {
        let cfg = Config::load(None).unwrap();
        let time: Vec<f64> = (0..=400).map(|i| i as f64 / 100.0).collect();
        let response = Response::new(&time, vec![("y_C_m".into(), time.iter().map(|t| t.sin()).collect())]).unwrap();
        assert_eq!(TimeBase::of(&response, 100.0, 4.0), TimeBase { rate_differs: false, longer: false });
        assert_eq!(TimeBase::of(&response, 200.0, 3.9), TimeBase { rate_differs: true, longer: true });
        let speed = cfg.speed();
        let wheelbase = cfg.vehicle.wheelbase();
        let long = cfg.track.generate(cfg.vehicle.wheelbase(), &speed, 4.0).unwrap();
        check_track_covers(&long, speed, wheelbase, &response).unwrap();
        let short = cfg.track.generate(cfg.vehicle.wheelbase(), &speed, 0.5).unwrap();
        assert!(check_track_covers(&short, speed, wheelbase, &response).is_err());
        // a healthy set-up needs its law for both groups
        let mut groups = linear_groups(&cfg);
        groups.remove(&(ModelKind::Linear, Group::B));
        let err = RideSetup::healthy(cfg.vehicle, &groups, ModelKind::Linear, &long, speed, cfg.sim_options().unwrap());
        assert!(err.unwrap_err().to_string().contains("no linear element for group B"));
    }
}
