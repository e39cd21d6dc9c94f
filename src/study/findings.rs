//! The paper's findings (docs/model.md §6), checked against a calibration
//! and the rides of the five laws.

use super::ride::RideRecord;
use crate::calibrate::CalibrationResult;
use crate::hysteresis::ModelKind;
use crate::signal::welch::Psd;

/// One of the paper's findings, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// Number in docs/model.md §6.
    pub number: usize,
    /// The paper's claim.
    pub claim: String,
    /// Whether hysfit, with this configuration, shows it.
    pub reproduced: bool,
    /// The numbers behind the verdict.
    pub evidence: String,
    /// The scalar the verdict rests on, oriented so that the claim holds
    /// when it is above [`MARGIN_THRESHOLD`] (0): a difference of the
    /// compared quantities, or a ratio's distance from its bound. Summarised
    /// over track realisations by [`super::ensemble_findings`].
    pub margin: f64,
    /// Whether the finding rests on the calibration only (finding 1), so
    /// that its margin is the same over every track realisation.
    pub calibration_only: bool,
}

/// The threshold of every [`Finding::margin`]: the claim holds above it.
pub const MARGIN_THRESHOLD: f64 = 0.0;

fn ride(rides: &[RideRecord], m: ModelKind) -> Option<&RideRecord> {
    rides.iter().find(|r| r.model == m)
}

fn sd(r: &RideRecord, ch: &str) -> f64 {
    r.stats.get(ch).map_or(f64::NAN, |s| s.std)
}

fn mean(r: &RideRecord, ch: &str) -> f64 {
    r.stats.get(ch).map_or(f64::NAN, |s| s.mean)
}

/// Share of the PSD's integral above `f0` Hz.
fn band_power(p: &Psd, f0: f64) -> f64 {
    super::ensemble::band_power(p, f0, f64::INFINITY)
}

/// Check the five findings of docs/model.md §6 against a calibration and the
/// rides (varying speed) of the five laws.
pub fn findings(calibration: &[CalibrationResult], rides: &[RideRecord]) -> Vec<Finding> {
    let mut out = Vec::new();
    let hysteretic = [ModelKind::Bilinear, ModelKind::Bw, ModelKind::Ww, ModelKind::Gbw];

    // 1. bilinear worst, gbw best RMS loop-area error in both groups
    {
        let mut ok_bil = true;
        let mut ok_gbw = true;
        let mut seen = false;
        let mut ev = Vec::new();
        // min over the groups of rms(bilinear) − max rms(others), and of
        // min rms(others) − rms(gbw)
        let (mut m_bil, mut m_gbw) = (f64::INFINITY, f64::INFINITY);
        for g in crate::vehicle::Group::ALL {
            let rows: Vec<(ModelKind, f64)> =
                calibration.iter().filter(|c| c.group == g).map(|c| (c.model, c.assessment.rms_j)).collect();
            if rows.is_empty() {
                continue;
            }
            seen = true;
            let worst = rows.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap().0;
            let best = rows.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap().0;
            ok_bil &= worst == ModelKind::Bilinear;
            ok_gbw &= best == ModelKind::Gbw;
            let rms = |m: ModelKind| rows.iter().find(|r| r.0 == m).map_or(f64::NAN, |r| r.1);
            let others = |x: ModelKind| rows.iter().filter(move |r| r.0 != x).map(|r| r.1);
            m_bil = m_bil.min(rms(ModelKind::Bilinear) - others(ModelKind::Bilinear).fold(f64::NEG_INFINITY, f64::max));
            m_gbw = m_gbw.min(others(ModelKind::Gbw).fold(f64::INFINITY, f64::min) - rms(ModelKind::Gbw));
            let list: Vec<String> = rows.iter().map(|(m, r)| format!("{m} {r:.4} J")).collect();
            ev.push(format!("group {g}: {} (largest {worst}, smallest {best})", list.join(", ")));
        }
        if seen {
            out.push(Finding {
                number: 1,
                claim: "Bilinear has the largest RMS loop-area error in both groups".into(),
                reproduced: ok_bil,
                evidence: ev.join("; "),
                margin: m_bil,
                calibration_only: true,
            });
            out.push(Finding {
                number: 1,
                claim: "gbw has the smallest RMS loop-area error, despite the fewest calibrated parameters".into(),
                reproduced: ok_gbw,
                evidence: ev.join("; "),
                margin: m_gbw,
                calibration_only: true,
            });
        }
    }

    let Some(lin) = ride(rides, ModelKind::Linear) else { return out };
    // 2. symmetric laws barely move the means; ww and gbw shift them
    {
        let chans = ["y_C_m", "y_1_m", "y_2_m"];
        let shift = |r: &RideRecord| {
            chans.iter().map(|c| ((mean(r, c) - mean(lin, c)) / sd(lin, c)).abs()).fold(0.0f64, f64::max)
        };
        let sym: Vec<(ModelKind, f64)> =
            [ModelKind::Bilinear, ModelKind::Bw].iter().filter_map(|&m| ride(rides, m).map(|r| (m, shift(r)))).collect();
        let asym: Vec<(ModelKind, f64)> =
            [ModelKind::Ww, ModelKind::Gbw].iter().filter_map(|&m| ride(rides, m).map(|r| (m, shift(r)))).collect();
        let max_sym = sym.iter().map(|x| x.1).fold(0.0, f64::max);
        let min_asym = asym.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
        let list: Vec<String> = sym.iter().chain(&asym).map(|(m, s)| format!("{m} {s:.3}")).collect();
        out.push(Finding {
            number: 2,
            claim: "Symmetric laws barely move the body and bogie means; ww and gbw shift them".into(),
            reproduced: !sym.is_empty() && !asym.is_empty() && max_sym < min_asym,
            evidence: format!(
                "largest |mean − linear mean| / linear σ over y_C, y_1, y_2: {} (symmetric at most {max_sym:.3}, asymmetric at least {min_asym:.3})",
                list.join(", ")
            ),
            margin: if sym.is_empty() || asym.is_empty() { f64::NAN } else { min_asym - max_sym },
            calibration_only: false,
        });
    }
    // 3. hysteresis lowers force σ (bilinear ≈ linear in group A); group B displacements grow
    {
        let forces = ["F_3_N", "F_4_N", "F_7_N", "F_8_N"];
        let mut lower = true;
        let mut ev = Vec::new();
        let mut largest = f64::NEG_INFINITY;
        for &m in &hysteretic {
            if let Some(r) = ride(rides, m) {
                let ratios: Vec<f64> = forces.iter().map(|c| sd(r, c) / sd(lin, c)).collect();
                lower &= ratios.iter().all(|x| *x < 1.0);
                largest = ratios.iter().fold(largest, |a, x| a.max(*x));
                ev.push(format!("{m} σ_F/σ_F,lin = {}", ratios.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join("/")));
            }
        }
        out.push(Finding {
            number: 3,
            claim: "Hysteretic laws lower the force σ against linear".into(),
            reproduced: lower,
            evidence: format!("{} (F3/F4/F7/F8)", ev.join("; ")),
            margin: 1.0 - largest,
            calibration_only: false,
        });
        if let Some(b) = ride(rides, ModelKind::Bilinear) {
            let r: Vec<f64> = ["F_3_N", "F_4_N"].iter().map(|c| sd(b, c) / sd(lin, c)).collect();
            out.push(Finding {
                number: 3,
                claim: "Bilinear stays close to linear in group A (forces within 10 %)".into(),
                reproduced: r.iter().all(|x| (x - 1.0).abs() < 0.1),
                evidence: format!("bilinear σ_F3/σ_F3,lin = {:.3}, σ_F4/σ_F4,lin = {:.3}", r[0], r[1]),
                margin: 0.1 - r.iter().map(|x| (x - 1.0).abs()).fold(f64::NEG_INFINITY, f64::max),
                calibration_only: false,
            });
        }
        let disp = ["delta_7_m", "delta_8_m"];
        let mut grow = true;
        let mut ev = Vec::new();
        let mut least = f64::INFINITY;
        for &m in &hysteretic {
            if let Some(r) = ride(rides, m) {
                let ratios: Vec<f64> = disp.iter().map(|c| sd(r, c) / sd(lin, c)).collect();
                grow &= ratios.iter().all(|x| *x > 1.0);
                least = ratios.iter().fold(least, |a, x| a.min(*x));
                ev.push(format!("{m} {:.3}/{:.3}", ratios[0], ratios[1]));
            }
        }
        out.push(Finding {
            number: 3,
            claim: "Group B (bogie–wheel) displacements grow".into(),
            reproduced: grow,
            evidence: format!("σ_δ/σ_δ,lin of δ7/δ8: {}", ev.join("; ")),
            margin: least - 1.0,
            calibration_only: false,
        });
    }
    // 4. lower PSD at higher frequencies, dominant frequencies slightly down
    {
        let f0 = 5.0;
        let hi = |r: &RideRecord| r.psd_of("y_C_m").map_or(f64::NAN, |p| band_power(p, f0));
        let mut lower = true;
        let mut down = true;
        let mut sum_f = 0.0;
        let mut count = 0.0;
        let mut ev = Vec::new();
        let (mut largest_ratio, mut largest_f) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        let f_lin = lin.dominant.get("y_C_m").and_then(|f| f.first().copied()).unwrap_or(f64::NAN);
        for &m in &hysteretic {
            if let Some(r) = ride(rides, m) {
                let ratio = hi(r) / hi(lin);
                let f = r.dominant.get("y_C_m").and_then(|f| f.first().copied()).unwrap_or(f64::NAN);
                lower &= ratio < 1.0;
                down &= f <= f_lin;
                largest_ratio = largest_ratio.max(ratio);
                largest_f = largest_f.max(f);
                sum_f += f;
                count += 1.0;
                ev.push(format!("{m}: power above {f0} Hz × {ratio:.3}, f1 = {f:.2} Hz"));
            }
        }
        out.push(Finding {
            number: 4,
            claim: format!("Hysteresis lowers the y_C PSD at higher frequencies (above {f0} Hz)"),
            reproduced: lower,
            evidence: ev.join("; "),
            margin: 1.0 - largest_ratio,
            calibration_only: false,
        });
        out.push(Finding {
            number: 4,
            claim: "Hysteresis moves the dominant frequency of y_C slightly down".into(),
            // none above linear, and lower on average
            reproduced: down && count > 0.0 && sum_f / count < f_lin,
            evidence: format!(
                "linear f1 = {f_lin:.2} Hz, mean of the hysteretic laws {:.2} Hz; {}",
                sum_f / count.max(1.0),
                ev.join("; ")
            ),
            // f_lin − mean f1 when no law is above linear, else how far the
            // highest is above (negative)
            margin: if down { f_lin - sum_f / count.max(1.0) } else { f_lin - largest_f },
            calibration_only: false,
        });
    }
    // 5. bilinear and gbw take about 1.5× the time of the others; judged by
    // the integrator's right-hand-side evaluations (machine-independent; the
    // wall times of rides run side by side are noisy)
    {
        let t = |m: ModelKind| ride(rides, m).map_or(f64::NAN, |r| r.summary.seconds);
        let e = |m: ModelKind| ride(rides, m).map_or(f64::NAN, |r| r.summary.stats.rhs_evaluations as f64);
        let others = (e(ModelKind::Bw) + e(ModelKind::Ww)) / 2.0;
        let (rb, rg) = (e(ModelKind::Bilinear) / others, e(ModelKind::Gbw) / others);
        out.push(Finding {
            number: 5,
            claim: "Bilinear and gbw take about 1.5× the time of the others".into(),
            reproduced: rb > 1.2 && rg > 1.2,
            evidence: format!(
                "right-hand-side evaluations: bilinear / mean(bw, ww) = {rb:.2}, gbw / mean(bw, ww) = {rg:.2} (hysfit locates the \
switches of bilinear and gbw instead of stepping through them); wall time per ride: linear {:.2} s, bilinear {:.2} s, bw {:.2} s, \
ww {:.2} s, gbw {:.2} s (MATLAB: 20–30 min per hour of ride)",
                t(ModelKind::Linear),
                t(ModelKind::Bilinear),
                t(ModelKind::Bw),
                t(ModelKind::Ww),
                t(ModelKind::Gbw)
            ),
            margin: rb.min(rg) - 1.2,
            calibration_only: false,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::stats::Stats;
    use std::collections::BTreeMap;
    use crate::vehicle::SimSummary;

    /// A ride whose channels have the given (mean, σ); PSD of y_C flat at
    /// `hi` above 5 Hz; dominant frequency f1; `rhs` evaluations.
    fn fake(model: ModelKind, mean: f64, sd_force: f64, sd_disp: f64, hi: f64, f1: f64, rhs: u64) -> RideRecord {
        let st = |mean: f64, std: f64| Stats { mean, std, min: 0.0, max: 0.0, rms: 0.0 };
        let mut stats = BTreeMap::new();
        for c in ["y_C_m", "y_1_m", "y_2_m"] {
            stats.insert(c.to_string(), st(mean, 1.0));
        }
        for c in ["F_3_N", "F_4_N", "F_7_N", "F_8_N"] {
            stats.insert(c.to_string(), st(0.0, sd_force));
        }
        for c in ["delta_7_m", "delta_8_m"] {
            stats.insert(c.to_string(), st(0.0, sd_disp));
        }
        let freq: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
        let density = freq.iter().map(|f| if *f >= 5.0 { hi } else { 1.0 }).collect();
        let psd = vec![("y_C_m".to_string(), Psd { freq, density })];
        let mut dominant = BTreeMap::new();
        dominant.insert("y_C_m".to_string(), vec![f1]);
        let mut summary = SimSummary { stats: Default::default(), seconds: 1.0, samples: 0 };
        summary.stats.rhs_evaluations = rhs;
        RideRecord {
            model,
            summary,
            stats,
            psd,
            dominant,
            comfort: vec![],
            window_time: vec![],
            window: BTreeMap::new(),
            duration_s: 0.0,
            distance_m: 0.0,
            energy_residual: 0.0,
        }
    }

    fn verdict(f: &[Finding], claim_start: &str) -> bool {
        let x = f.iter().find(|x| x.claim.starts_with(claim_start)).unwrap_or_else(|| panic!("{claim_start}"));
        // the margin is on the claimed side exactly when the verdict says so
        assert_eq!(x.reproduced, x.margin > MARGIN_THRESHOLD, "{x:?}");
        assert!(!x.calibration_only);
        x.reproduced
    }

    #[test]
    fn verdicts_follow_the_numbers() {
        // the paper's picture: asymmetric laws shift the means, forces fall,
        // group B displacements grow, high-frequency power falls, f1 drops,
        // bilinear and gbw cost 1.5×
        let rides = vec![
            fake(ModelKind::Linear, 0.0, 1.0, 1.0, 1.0, 1.0, 100),
            fake(ModelKind::Bilinear, 0.01, 0.95, 1.5, 0.5, 0.95, 150),
            fake(ModelKind::Bw, 0.0, 0.8, 1.2, 0.5, 0.9, 100),
            fake(ModelKind::Ww, 0.3, 0.8, 1.2, 0.5, 1.0, 100),
            fake(ModelKind::Gbw, 0.2, 0.8, 1.3, 0.5, 0.95, 150),
        ];
        let f = findings(&[], &rides);
        // no calibration given: no verdict on finding 1
        assert!(f.iter().all(|x| x.number != 1));
        for claim in ["Symmetric", "Hysteretic laws lower", "Bilinear stays close", "Group B", "Hysteresis lowers", "Hysteresis moves", "Bilinear and gbw"] {
            assert!(verdict(&f, claim), "{claim}: {:?}", f);
        }
        // and each verdict turns with its numbers
        let mut r = rides.clone();
        r[3] = fake(ModelKind::Ww, 0.3, 1.1, 0.9, 1.5, 1.1, 100);
        r[1] = fake(ModelKind::Bilinear, 0.5, 1.3, 1.5, 0.5, 0.95, 100);
        let f = findings(&[], &r);
        for claim in ["Symmetric", "Hysteretic laws lower", "Bilinear stays close", "Group B", "Hysteresis lowers", "Hysteresis moves", "Bilinear and gbw"] {
            assert!(!verdict(&f, claim), "{claim}: {:?}", f);
        }
    }

    #[test]
    fn band_power_integrates_above_the_corner() {
        let p = Psd { freq: vec![0.0, 1.0, 2.0, 3.0], density: vec![5.0, 5.0, 2.0, 2.0] };
        assert_eq!(band_power(&p, 2.0), 4.0);
    }
}

