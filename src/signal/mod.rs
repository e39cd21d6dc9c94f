//! Signal processing on in-memory series: statistics ([`stats`]), Welch
//! power spectral densities with MATLAB `pwelch`'s defaults ([`welch`]),
//! peak picking for dominant frequencies ([`peaks`]), and ride-comfort
//! indices of an acceleration record ([`comfort`]: ISO 2631-1, EN 12299,
//! Sperling), and summaries over an ensemble of realisations with t-intervals
//! ([`ensemble`]), and a zero-phase low-pass filter ([`filter`]). Pure
//! functions.

pub mod comfort;
pub mod ensemble;
pub mod filter;
pub mod peaks;
pub mod stats;
pub mod welch;
