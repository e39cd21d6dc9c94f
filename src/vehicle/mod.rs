//! The 7-DOF rail vehicle of the paper (§3; docs/model.md §3): body bounce,
//! pitch and roll, and bounce and roll of two bogies, on eight suspension
//! elements, each with its own law.
//!
//! ```text
//! q = [y_C, θ_C, φ_C, y₁, φ₁, y₂, φ₂]
//! δ = D_q q + D_u u(t),   δ̇ = D_q q̇ + D_u u̇(t)
//! M q̈ = −D_qᵀ F(δ, δ̇, z),   ż_i = Ψ_i(δ_i, δ̇_i, z_i)
//! ```
//!
//! with u = [u_rear_left, u_rear_right, u_front_left, u_front_right] the
//! rail heights under the wheels. Gravity and static preload are left out
//! (motion about static equilibrium), as in the paper. The state carries
//! q, q̇, the eight z and two energy integrals (work done by the wheel
//! inputs, energy dissipated), 24 numbers in all. Each output sample also
//! carries q̈, the right-hand side at its state and time, and from it the
//! vertical accelerations of the body's floor points and of the bogies
//! ([`model::floor_accelerations`]).

pub mod channels;
pub mod excitation;
pub mod group;
pub mod model;
pub mod params;

pub use group::Group;
pub use model::{Excitation, Sample, SimOptions, SimSummary, Vehicle};
pub use params::VehicleParams;
