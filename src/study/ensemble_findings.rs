//! The paper's findings over an ensemble of track realisations: each
//! finding's margin ([`Finding::margin`], the scalar its single-ride
//! verdict rests on, on the claimed side when above
//! [`MARGIN_THRESHOLD`]) summarised over the realisations
//! ([`Summary`]: mean, 95 % t-interval, spread), and two verdicts:
//!
//! * **reproduced** when the mean margin is on the claimed side (above
//!   the threshold);
//! * **significant** when the 95 % interval of the mean excludes the
//!   threshold, so that the verdict is the law's and not the track's.
//!
//! The findings on the calibration only (finding 1) have the same margin
//! in every realisation: their interval is the single value, significant
//! unless it is the threshold itself. Pure computation; no file IO.

use super::findings::{Finding, MARGIN_THRESHOLD};
use crate::error::{Error, Result};
use crate::signal::ensemble::Summary;

/// One finding's margin over the realisations, and its verdicts.
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleFinding {
    /// Number in docs/model.md §6.
    pub number: usize,
    /// The paper's claim.
    pub claim: String,
    /// Whether the finding rests on the calibration only (the same margin
    /// in every realisation: N-independent).
    pub calibration_only: bool,
    /// The threshold the margin must exceed ([`MARGIN_THRESHOLD`]).
    pub threshold: f64,
    /// The margin over the realisations (non-finite margins are left out
    /// of it).
    pub margin: Summary,
}

impl EnsembleFinding {
    /// A finding with no realisation yet.
    pub fn new(number: usize, claim: &str, calibration_only: bool) -> Self {
        EnsembleFinding { number, claim: claim.to_string(), calibration_only, threshold: MARGIN_THRESHOLD, margin: Summary::default() }
    }

    /// The finding over the given per-realisation margins, in realisation order.
    pub fn from_margins(number: usize, claim: &str, calibration_only: bool, margins: &[f64]) -> Self {
        let mut f = Self::new(number, claim, calibration_only);
        margins.iter().for_each(|&m| f.push(m));
        f
    }

    /// Add the next realisation's margin (a non-finite one is left out).
    pub fn push(&mut self, margin: f64) {
        if margin.is_finite() {
            self.margin.push(margin);
        }
    }

    /// Whether the mean margin is on the claimed side of the threshold.
    pub fn reproduced(&self) -> bool {
        self.margin.count() > 0 && self.margin.mean() > self.threshold
    }

    /// Whether the 95 % interval of the mean margin excludes the threshold
    /// (a finding on the calibration only: its margin is not the threshold).
    pub fn significant(&self) -> bool {
        if self.calibration_only {
            return self.margin.count() > 0 && self.margin.mean() != self.threshold;
        }
        self.margin.excludes(self.threshold)
    }

    /// The verdicts in words: `reproduced, significant at 95 %`.
    pub fn verdict(&self) -> String {
        format!(
            "{}, {}",
            if self.reproduced() { "reproduced" } else { "not reproduced" },
            if self.significant() { "significant at 95 %" } else { "not significant at 95 %" }
        )
    }

    /// The margin in words: `margin 0.0123 [0.0101, 0.0145] (95 % CI over 20
    /// realisations, σ 0.0031, 0.0071 … 0.0190)`.
    pub fn describe(&self) -> String {
        let m = &self.margin;
        if self.calibration_only {
            return format!("margin {:.4} (calibration only: the same in every track realisation)", m.mean());
        }
        let ci = m.ci95().map_or("no interval".to_string(), |(lo, hi)| format!("[{lo:.4}, {hi:.4}]"));
        let (lo, hi) = m.range();
        format!("margin {:.4} {ci} (95 % CI over {} realisations, σ {:.4}, {lo:.4} … {hi:.4})", m.mean(), m.count(), m.std())
    }

    /// As JSON: `margin` ([`Summary::to_json`]), `threshold`, `reproduced`,
    /// `significant`, `calibration_only`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "margin": self.margin.to_json(),
            "threshold": self.threshold,
            "reproduced": self.reproduced(),
            "significant": self.significant(),
            "calibration_only": self.calibration_only,
        })
    }
}

/// The findings of every realisation so far, pushed in realisation order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FindingsEnsemble {
    realisations: usize,
    findings: Vec<EnsembleFinding>,
}

impl FindingsEnsemble {
    /// None yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add the next realisation's findings ([`super::findings::findings`]
    /// of its rides); every realisation must give the same findings in the
    /// same order.
    pub fn push(&mut self, found: &[Finding]) -> Result<()> {
        if self.realisations == 0 {
            self.findings = found.iter().map(|f| EnsembleFinding::new(f.number, &f.claim, f.calibration_only)).collect();
        }
        if found.len() != self.findings.len() || found.iter().zip(&self.findings).any(|(a, b)| a.claim != b.claim) {
            return Err(Error::Input(format!("realisation {}: not the findings of the first realisation", self.realisations)));
        }
        for (e, f) in self.findings.iter_mut().zip(found) {
            e.push(f.margin);
        }
        self.realisations += 1;
        Ok(())
    }

    /// The number of realisations pushed.
    pub fn realisations(&self) -> usize {
        self.realisations
    }

    /// The findings, in [`super::findings::findings`] order.
    pub fn findings(&self) -> &[EnsembleFinding] {
        &self.findings
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_four_verdicts_follow_the_margins() {
        // mean 0.1, interval about ±0.012: reproduced and significant
        let a = EnsembleFinding::from_margins(3, "a", false, &[0.09, 0.1, 0.11, 0.1, 0.1]);
        assert!(a.reproduced() && a.significant(), "{}", a.describe());
        // mean 0.01, interval about ±0.12: reproduced, not significant
        let b = EnsembleFinding::from_margins(3, "b", false, &[0.11, -0.09, 0.11, -0.09, 0.01]);
        assert!(b.reproduced() && !b.significant(), "{}", b.describe());
        // mean −0.01 with a wide interval: neither
        let c = EnsembleFinding::from_margins(3, "c", false, &[-0.11, 0.09, -0.11, 0.09, -0.01]);
        assert!(!c.reproduced() && !c.significant(), "{}", c.describe());
        // mean −0.1, tight: not reproduced, significantly
        let d = EnsembleFinding::from_margins(3, "d", false, &[-0.09, -0.1, -0.11, -0.1, -0.1]);
        assert!(!d.reproduced() && d.significant(), "{}", d.describe());
        assert_eq!(d.verdict(), "not reproduced, significant at 95 %");
        // significant exactly when the interval excludes the threshold
        for f in [&a, &b, &c, &d] {
            let (lo, hi) = f.margin.ci95().unwrap();
            assert_eq!(f.significant(), lo > 0.0 || hi < 0.0);
            let j = f.to_json();
            assert_eq!(j["reproduced"], f.reproduced());
            assert_eq!(j["significant"], f.significant());
            assert_eq!(j["margin"]["realisations"], 5);
        }
    }

    #[test]
    fn calibration_findings_and_single_realisations() {
        // the same margin in each realisation: no spread, significant
        let f = EnsembleFinding::from_margins(1, "cal", true, &[0.2; 4]);
        assert_eq!(f.margin.std(), 0.0);
        assert!(f.reproduced() && f.significant());
        assert!(f.describe().contains("calibration only"));
        // one realisation: a verdict, but no interval and so no significance
        let one = EnsembleFinding::from_margins(2, "one", false, &[0.3]);
        assert!(one.reproduced() && !one.significant());
        // NaN margins are left out; none at all: not reproduced
        let none = EnsembleFinding::from_margins(2, "none", false, &[f64::NAN]);
        assert!(!none.reproduced() && !none.significant() && none.margin.count() == 0);
    }

    #[test]
    fn the_ensemble_pushes_in_order_and_checks_the_claims() {
        let f = |claim: &str, margin: f64| Finding { number: 2, claim: claim.into(), reproduced: margin > 0.0, evidence: String::new(), margin, calibration_only: false };
        let mut e = FindingsEnsemble::new();
        for m in [0.1, 0.2, 0.3] {
            e.push(&[f("x", m), f("y", -m)]).unwrap();
        }
        assert_eq!(e.realisations(), 3);
        assert!((e.findings()[0].margin.mean() - 0.2).abs() < 1e-15);
        assert!(!e.findings()[1].reproduced());
        assert!(e.push(&[f("x", 0.1)]).is_err());
        assert!(e.push(&[f("x", 0.1), f("z", 0.1)]).is_err());
    }
}
