//! Dominant frequencies of a PSD (paper Table 4): the highest maxima of
//! the PSD after a centred moving average, each the highest point within
//! ±[`MIN_SEPARATION_HZ`] of itself, above [`F_MIN_HZ`].
//!
//! Stated smoothing: a moving average over ±[`SMOOTH_HALF_WIDTH_HZ`] (at
//! least ±2 bins). A one-hour Welch estimate has bins of 0.76 mHz whose
//! scatter (χ² with 16 degrees of freedom, ±35 %) would otherwise make every
//! broad resonance a cluster of "peaks" a few bins apart. Frequencies below
//! `F_MIN_HZ` are quasi-static following of long track waves, not modes.

use super::welch::Psd;

/// Half width of the moving average (Hz).
pub const SMOOTH_HALF_WIDTH_HZ: f64 = 0.05;
/// Smallest distance between two reported peaks (Hz).
pub const MIN_SEPARATION_HZ: f64 = 0.3;
/// Peaks below this frequency are not reported (Hz).
pub const F_MIN_HZ: f64 = 0.3;

/// The `count` highest peaks as (frequency Hz, smoothed density), highest first.
pub fn dominant(psd: &Psd, count: usize) -> Vec<(f64, f64)> {
    let d = &psd.density;
    let n = d.len();
    if n < 3 {
        return Vec::new();
    }
    let df = psd.freq[1] - psd.freq[0];
    let m = ((SMOOTH_HALF_WIDTH_HZ / df).round() as usize).max(2);
    // running sums for an O(n) moving average
    let mut cum = vec![0.0; n + 1];
    for i in 0..n {
        cum[i + 1] = cum[i] + d[i];
    }
    let smooth: Vec<f64> = (0..n)
        .map(|i| {
            let lo = i.saturating_sub(m);
            let hi = (i + m).min(n - 1);
            (cum[hi + 1] - cum[lo]) / (hi - lo + 1) as f64
        })
        .collect();
    // a peak is the highest point within ±MIN_SEPARATION_HZ of itself
    let w = ((MIN_SEPARATION_HZ / df).round() as usize).max(1);
    let mut cands: Vec<(f64, f64)> = (1..n - 1)
        .filter(|&i| psd.freq[i] >= F_MIN_HZ && smooth[i] > smooth[i - 1] && smooth[i] >= smooth[i + 1])
        .filter(|&i| {
            let lo = i.saturating_sub(w);
            let hi = (i + w).min(n - 1);
            smooth[lo..=hi].iter().all(|&v| v <= smooth[i])
        })
        .map(|i| (psd.freq[i], smooth[i]))
        .collect();
    cands.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for c in cands {
        if out.len() == count {
            break;
        }
        if out.iter().all(|p| (p.0 - c.0).abs() >= MIN_SEPARATION_HZ) {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_bumps_found_highest_first_and_clusters_merged() {
        let freq: Vec<f64> = (0..2000).map(|i| i as f64 * 0.01).collect();
        // two resonances plus a ripple that would create local maxima every 3 bins
        let density: Vec<f64> = freq
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let ripple = 1.0 + 0.3 * ((i % 3) as f64 - 1.0);
                ripple * (1.0 / (1.0 + ((f - 4.0) / 0.3).powi(2)) + 3.0 / (1.0 + ((f - 12.0) / 0.3).powi(2)))
            })
            .collect();
        let p = dominant(&Psd { freq, density }, 3);
        assert!((p[0].0 - 12.0).abs() < 0.05 && (p[1].0 - 4.0).abs() < 0.05, "{p:?}");
        // no second peak within the separation of the first two
        for w in p.windows(2) {
            assert!((w[0].0 - w[1].0).abs() >= MIN_SEPARATION_HZ);
        }
    }
}
