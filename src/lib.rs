//! # hysfit
//!
//! Hysteresis laws for suspension elements, their calibration to a linear
//! reference by energy per cycle, and (later) a 7-DOF rail-vehicle digital
//! twin. See MODEL.md of the project for every equation and sign.
//!
//! * [`hysteresis`]: the five laws behind the [`hysteresis::Hysteresis`] trait, and
//!   [`hysteresis::energy`], energy dissipated per steady cycle.
//! * [`calibrate`]: the paper's energy-matching problem (an argmin cost function).
//! * [`fit`]: solver choice (Nelder–Mead, particle swarm, both) over argmin's executor.
//! * [`ode`]: Dormand–Prince 5(4) and RK4 steppers.
//! * [`io`], [`plot`]: the only modules that touch files.
//!
//! Source: Sága, Minárik, Vaško, Majko, "Implementation of Hysteretic Models
//! into Mechanical Systems for the Purpose of Digital Twin Modelling to
//! Support the Technical Diagnostics", CMES 146(3), 2026.

pub mod error;
pub mod hysteresis;
pub mod ode;

pub use error::{Error, Result};
pub mod calibrate;
pub mod fit;
pub mod identify;
pub mod io;
pub mod plot;
pub mod report;
pub mod signal;
pub mod study;
pub mod track;
pub mod vehicle;
