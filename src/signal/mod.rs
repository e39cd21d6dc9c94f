//! Signal processing on in-memory series: statistics ([`stats`]), Welch
//! power spectral densities with MATLAB `pwelch`'s defaults ([`welch`]), and
//! peak picking for dominant frequencies ([`peaks`]). Pure functions.

pub mod peaks;
pub mod stats;
pub mod welch;
