//! # hysfit
//!
//! Hysteresis laws for suspension elements, their calibration to a linear
//! reference by energy per cycle, their identification from measurements,
//! and a 7-DOF rail-vehicle digital twin that carries them. See docs/model.md
//! for every equation and sign, and docs/decisions.md for the design choices.
//!
//! * [`hysteresis`]: the paper's five laws and the degrading, pinching
//!   Bouc–Wen–Baber–Noori law behind the [`hysteresis::Hysteresis`] trait, and
//!   [`hysteresis::energy`], energy dissipated per steady cycle.
//! * [`calibrate`]: the paper's energy-matching problem (an argmin cost function).
//! * [`identify`]: output-error identification from force–displacement
//!   records (Clarabel for the linear part, a multi-start search polished by
//!   Levenberg–Marquardt for the shape, 95 % intervals, AIC/BIC) and from a
//!   vehicle's response.
//! * [`oscillator`]: a mass on any element law driven by a known force
//!   (RK4 with the input resampled band-limited or by spline), its periodic
//!   steady state and energy balance; the Bouc–Wen benchmark's system.
//! * [`fit`]: solver choice (Nelder–Mead, particle swarm, both) over argmin's executor.
//! * [`ode`]: Dormand–Prince 5(4) and RK4 steppers.
//! * [`track`], [`vehicle`], [`signal`]: ORE B176 tracks, the 7-DOF vehicle,
//!   statistics, Welch PSDs and dominant frequencies.
//! * [`study`], [`report`]: the paper's study as data, its findings checked,
//!   and a report as Markdown or HTML.
//! * [`io`], [`plot`]: the only modules that touch files (plot renders bytes).
//!
//! Source: Sága, Minárik, Vaško, Majko, "Implementation of Hysteretic Models
//! into Mechanical Systems for the Purpose of Digital Twin Modelling to
//! Support the Technical Diagnostics", CMES 146(3), 2026.

// `!(x > 0.0)` rejects NaN with the bad value, where `x <= 0.0` would let it
// through: every such test in the crate is meant that way.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod error;
mod hermite;
pub mod hysteresis;
pub mod ode;

pub use error::{Error, Result};
pub mod calibrate;
pub mod fit;
pub mod identify;
pub mod io;
pub mod limits;
pub mod oscillator;
pub mod plot;
pub mod report;
pub mod signal;
pub mod study;
pub mod track;
pub mod vehicle;
