//! Caps on every size a user can ask for, checked before any work starts.
//!
//! A size is judged by what the run would need: the memory its samples
//! would take ([`check_memory`], at most [`MAX_MEMORY_BYTES`]), or for
//! counts that cost time rather than memory (iterations, restarts,
//! amplitudes) a fixed cap far above any useful value. A refusal is an
//! input error (exit 2) naming the flag or key, the value, what it would
//! need and the cap.
//!
//! | size | cap |
//! |---|---|
//! | samples held in memory (ride series, loop, synthetic record) | [`MAX_MEMORY_BYTES`] = 2 GB |
//! | `[reference] amplitude_count` | [`MAX_AMPLITUDES`] = 10 000 |
//! | `[solver] pso_particles` | [`MAX_PARTICLES`] = 10 000 |
//! | `[solver] pso_iterations`, `nm_max_iterations` | [`MAX_ITERATIONS`] = 1 000 000 |
//! | `[solver] nm_restarts` | [`MAX_RESTARTS`] = 1 000 |
//! | `loop --cycles` | [`MAX_CYCLES`] = 100 000 |

use crate::error::{Error, Result};

/// Memory a run's samples may take (bytes): 2 GB, a tenth of the project's
/// 24 GiB machines and most laptops' free memory.
pub const MAX_MEMORY_BYTES: f64 = 2e9;
/// Amplitudes of the energy calibration (the paper uses 24).
pub const MAX_AMPLITUDES: usize = 10_000;
/// Particles of a swarm.
pub const MAX_PARTICLES: usize = 10_000;
/// Iterations of a swarm or of one Nelder–Mead run.
pub const MAX_ITERATIONS: u64 = 1_000_000;
/// Nelder–Mead restarts.
pub const MAX_RESTARTS: usize = 1_000;
/// Cycles of `loop --cycles`.
pub const MAX_CYCLES: usize = 100_000;

/// Bytes in a human unit (kB, MB, GB, TB).
pub fn human_bytes(b: f64) -> String {
    let units = [("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)];
    for (u, s) in units {
        if b >= s {
            return format!("{:.1} {u}", b / s);
        }
    }
    format!("{b:.0} B")
}

/// Refuse `count` items of `bytes_each` bytes when they exceed
/// [`MAX_MEMORY_BYTES`]; `setting` names the flag or key and its value
/// (`"--rate 1e9"`), `what` the items (`"samples"`).
pub fn check_memory(setting: &str, what: &str, count: f64, bytes_each: f64) -> Result<()> {
    let need = count * bytes_each;
    if need.is_finite() && need <= MAX_MEMORY_BYTES {
        return Ok(());
    }
    let need = if need.is_finite() { human_bytes(need) } else { "unbounded memory".into() };
    Err(Error::Input(format!(
        "{setting}: would need {need} of {what} ({count:.3e} × {bytes_each} B); at most {}",
        human_bytes(MAX_MEMORY_BYTES)
    )))
}

/// Refuse a count above its cap; `name` is the flag or key.
pub fn check_count(name: &str, value: u64, cap: u64) -> Result<()> {
    if value <= cap {
        Ok(())
    } else {
        Err(Error::Input(format!("{name} = {value}: at most {cap}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_refusals_say_what_the_run_would_need() {
        // 1e9 Hz for an hour, 8 kept channels of 8 bytes: 2.3e14 B
        let e = check_memory("--rate 1e9", "samples", 3.6e12, 64.0).unwrap_err();
        let m = e.to_string();
        assert!(e.is_input_error());
        assert!(m.starts_with("--rate 1e9: would need 230.4 TB of samples") && m.ends_with("at most 2.0 GB"), "{m}");
        assert!(check_memory("--rate 100", "samples", 3.6e5, 64.0).is_ok());
        // exactly at the cap passes, one byte over fails
        assert!(check_memory("x", "bytes", MAX_MEMORY_BYTES, 1.0).is_ok());
        assert!(check_memory("x", "bytes", MAX_MEMORY_BYTES + 1.0, 1.0).is_err());
        assert!(check_memory("x", "bytes", f64::INFINITY, 1.0).unwrap_err().to_string().contains("unbounded"));
    }

    #[test]
    fn counts_name_the_key_and_cap() {
        assert!(check_count("solver.pso_iterations", MAX_ITERATIONS, MAX_ITERATIONS).is_ok());
        let m = check_count("solver.pso_iterations", 1_000_000_000, MAX_ITERATIONS).unwrap_err().to_string();
        assert_eq!(m, "solver.pso_iterations = 1000000000: at most 1000000");
        assert_eq!(human_bytes(9.6e9), "9.6 GB");
        assert_eq!(human_bytes(512.0), "512 B");
    }
}
