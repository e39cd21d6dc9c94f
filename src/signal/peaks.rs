//! Dominant frequencies of a PSD: the highest local maxima after a
//! centred moving average of 2m + 1 bins (m = [`SMOOTH_HALF_WIDTH`]), which
//! keeps the Welch estimate's bin-to-bin scatter from producing false peaks.
//! The DC bin is never a peak.

use super::welch::Psd;

/// Half width m of the moving average used before peak picking (bins).
pub const SMOOTH_HALF_WIDTH: usize = 2;

/// The `count` highest peaks as (frequency Hz, smoothed density), highest first.
pub fn dominant(psd: &Psd, count: usize) -> Vec<(f64, f64)> {
    let d = &psd.density;
    let n = d.len();
    let m = SMOOTH_HALF_WIDTH;
    let smooth: Vec<f64> = (0..n)
        .map(|i| {
            let lo = i.saturating_sub(m);
            let hi = (i + m).min(n - 1);
            d[lo..=hi].iter().sum::<f64>() / (hi - lo + 1) as f64
        })
        .collect();
    let mut peaks: Vec<(f64, f64)> = (1..n.saturating_sub(1))
        .filter(|&i| smooth[i] > smooth[i - 1] && smooth[i] >= smooth[i + 1])
        .map(|i| (psd.freq[i], smooth[i]))
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    peaks.truncate(count);
    peaks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_bumps_found_highest_first() {
        let freq: Vec<f64> = (0..200).map(|i| i as f64 * 0.1).collect();
        let density: Vec<f64> = freq
            .iter()
            .map(|f| 1.0 / (1.0 + ((f - 4.0) / 0.3).powi(2)) + 3.0 / (1.0 + ((f - 12.0) / 0.3).powi(2)))
            .collect();
        let p = dominant(&Psd { freq, density }, 3);
        assert!((p[0].0 - 12.0).abs() < 0.11 && (p[1].0 - 4.0).abs() < 0.11, "{p:?}");
    }
}
