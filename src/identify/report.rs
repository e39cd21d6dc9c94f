//! The record pipeline of `hysfit identify FILE.csv` (docs/model.md §7):
//! the laws fitted to a force–displacement record, the best of them by
//! BIC, and the damage indicators against a baseline. The command line maps
//! its flags to the laws and [`IdentifyOptions`], calls
//! [`identify_record`], and prints the [`RecordReport`].

use super::damage::{damage_indicators, Damage};
use super::{identify, identify_auto, Identified, IdentifyOptions, Record};
use crate::error::{Error, Result};
use crate::hysteresis::{Element, ModelKind};

/// The laws fitted to one record.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordReport {
    /// One fit per law, in the order asked.
    pub fits: Vec<Identified>,
    /// Index in `fits` of the chosen fit: the lowest BIC (the only fit when
    /// one law was asked).
    pub best: usize,
}

impl RecordReport {
    /// The chosen fit.
    pub fn chosen(&self) -> &Identified {
        &self.fits[self.best]
    }

    /// Whether the chosen fit can be trusted ([`crate::fit::trusted`]: at
    /// least two starts reached its best value).
    pub fn trusted(&self) -> bool {
        let c = self.chosen();
        crate::fit::trusted(c.starts, c.starts_agreeing)
    }

    /// The fits that did not converge.
    pub fn unconverged(&self) -> impl Iterator<Item = &Identified> {
        self.fits.iter().filter(|f| !f.converged)
    }

    /// Damage indicators of the chosen element against `baseline` at
    /// `amplitudes` (m), the viscous parts of W at ω (rad/s)
    /// ([`damage_indicators`]).
    pub fn damage(&self, baseline: &Element, amplitudes: &[f64], omega: f64) -> Result<Damage> {
        damage_indicators(baseline, &self.chosen().element, amplitudes, omega)
    }
}

/// Fit each of `models` to `record` with `opts`: one law alone
/// ([`identify`]), or several with warm starts between nested laws and the
/// best by BIC ([`identify_auto`]). An error when `models` is empty, and
/// (not converged) when the chosen fit's parameters are not finite.
pub fn identify_record(record: &Record, models: &[ModelKind], opts: &IdentifyOptions) -> Result<RecordReport> {
    let (fits, best) = match models {
        [] => return Err(Error::Input("no law to identify".into())),
        [one] => (vec![identify(record, *one, opts)?], 0),
        _ => identify_auto(record, models, opts)?,
    };
    fits[best].check_finite()?;
    Ok(RecordReport { fits, best })
}

impl Record {
    /// Smallest and largest δ (m).
    pub fn delta_range(&self) -> (f64, f64) {
        range(&self.delta)
    }

    /// Smallest and largest F (N).
    pub fn force_range(&self) -> (f64, f64) {
        range(&self.force)
    }

    /// The damage indicators' default amplitudes (m): 25 %, 50 % and
    /// 100 % of the largest |δ|.
    pub fn default_amplitudes(&self) -> Vec<f64> {
        let x = self.max_abs_delta();
        vec![0.25 * x, 0.5 * x, x]
    }

    /// The `amplitudes` (m) beyond the largest |δ| (by more than 10⁻⁹ of
    /// it), where indicators extrapolate the fitted law.
    pub fn beyond(&self, amplitudes: &[f64]) -> Vec<f64> {
        let x = self.max_abs_delta();
        amplitudes.iter().copied().filter(|&v| v > x * (1.0 + 1e-9)).collect()
    }
}

/// Smallest and largest value (±∞ for none).
fn range(v: &[f64]) -> (f64, f64) {
    v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::Linear;

    /// A linear element's record with a viscous part: δ = X sin t.
    fn linear_record() -> Record {
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.05).collect();
        let d: Vec<f64> = t.iter().map(|t| 0.01 * t.sin()).collect();
        let f: Vec<f64> = t.iter().map(|t| 2e5 * 0.01 * t.sin() + 3e3 * 0.01 * t.cos()).collect();
        Record::new(d, f, Some(t)).unwrap()
    }

    #[test]
    fn ranges_amplitudes_and_extrapolation() {
        let r = Record::new([-2.0, 1.0, 3.0, 0.0].repeat(5), [5.0, -1.0, 0.5, 2.0].repeat(5), None).unwrap();
        assert_eq!((r.delta_range(), r.force_range()), ((-2.0, 3.0), (-1.0, 5.0)));
        assert_eq!(r.default_amplitudes(), [0.75, 1.5, 3.0]);
        assert_eq!(r.beyond(&[1.0, 3.0, 3.0 + 1e-12, 3.1, 4.0]), [3.1, 4.0]);
    }

    #[test]
    fn one_law_is_fitted_alone_and_several_are_ranked_by_bic() {
        let rec = linear_record();
        let opts = IdentifyOptions::default();
        let one = identify_record(&rec, &[ModelKind::Linear], &opts).unwrap();
        assert_eq!((one.fits.len(), one.best), (1, 0));
        let Element::Linear(l) = &one.chosen().element else { panic!("a linear element") };
        assert!((l.k / 2e5 - 1.0).abs() < 1e-6 && (l.b / 3e3 - 1.0).abs() < 1e-3, "{l:?}");
        assert!(one.trusted() && one.unconverged().next().is_none());
        let two = identify_record(&rec, &[ModelKind::Linear, ModelKind::Bilinear], &opts).unwrap();
        assert_eq!(two.fits.len(), 2);
        let lowest = (0..2).min_by(|&a, &b| two.fits[a].metrics.bic.total_cmp(&two.fits[b].metrics.bic)).unwrap();
        assert_eq!(two.best, lowest);
        assert!(identify_record(&rec, &[], &opts).unwrap_err().to_string().contains("no law"));
    }

    #[test]
    fn damage_is_measured_on_the_chosen_element() {
        let rec = linear_record();
        let r = identify_record(&rec, &[ModelKind::Linear], &IdentifyOptions::default()).unwrap();
        let baseline = Element::Linear(Linear { k: 1e5, b: 3e3 });
        let d = r.damage(&baseline, &rec.default_amplitudes(), 1.0).unwrap();
        assert_eq!(d.baseline.len(), 3);
        // twice the baseline's stiffness
        let change = super::super::damage::relative_change(d.baseline[2].secant_stiffness, d.current[2].secant_stiffness);
        assert!((change - 1.0).abs() < 1e-3, "{change}");
    }
}
