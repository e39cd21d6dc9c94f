//! The cycle table ([`crate::identify::cycles`]) as CSV, one row per cycle,
//! each column name carrying its unit.

use crate::identify::cycles::Cycle;
use std::fmt::Write as _;

/// Column names of [`cycles_to_csv`].
pub const COLUMNS: [&str; 12] = [
    "cycle",
    "first_sample",
    "last_sample",
    "amplitude_m",
    "delta_max_m",
    "delta_min_m",
    "force_max_N",
    "force_min_N",
    "force_at_delta_max_N",
    "force_at_delta_min_N",
    "secant_stiffness_N_per_m",
    "energy_J",
];

/// The table as CSV: cycles numbered from 1, samples 1-based as in the
/// record's data rows.
pub fn cycles_to_csv(cycles: &[Cycle]) -> String {
    let mut s = COLUMNS.join(",") + "\n";
    for (j, c) in cycles.iter().enumerate() {
        let _ = writeln!(
            s,
            "{},{},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            j + 1,
            c.samples.0 + 1,
            c.samples.1 + 1,
            c.amplitude(),
            c.delta_max,
            c.delta_min,
            c.force_max,
            c.force_min,
            c.force_at_delta_max,
            c.force_at_delta_min,
            c.secant_stiffness(),
            c.energy_j
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_row_per_cycle_with_units_in_the_header() {
        let c = Cycle {
            samples: (0, 9),
            delta_max: 2e-3,
            delta_min: -2e-3,
            force_max: 210.0,
            force_min: -190.0,
            force_at_delta_max: 200.0,
            force_at_delta_min: -200.0,
            energy_j: 0.5,
        };
        let csv = cycles_to_csv(&[c, c]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].ends_with("secant_stiffness_N_per_m,energy_J"));
        let row: Vec<f64> = lines[2].split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(row[0], 2.0);
        assert_eq!((row[1], row[2]), (1.0, 10.0));
        assert_eq!(row[3], 2e-3);
        assert_eq!(row[10], 1e5);
    }
}
