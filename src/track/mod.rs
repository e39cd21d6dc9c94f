//! Track irregularity and speed: the inputs of the rail-vehicle model
//! (docs/model.md §4–5).
//!
//! * [`ore`]: the ORE B176 vertical-profile spectrum
//!   S(Ω) = A b² / ((Ω² + a²)(Ω² + b²)) (one-sided, m²/(rad/m)) and its
//!   quality classes.
//! * [`speed`]: the ride's speed profile v(t) (half-cosine ramps) and the
//!   distance s(t) = ∫₀ᵗ v dτ in closed form.
//! * [`profile`]: a two-rail profile (heights and slopes on a distance grid)
//!   evaluated as a C¹ cubic Hermite interpolant.
//! * [`settings`]: the `[track]` settings of a generated track and the
//!   profile they give for a ride.
//! * [`generate`]: random profiles from the spatial shaping filter
//!   U'' + (a+b)U' + abU = g ξ(s), g² = π A b², and from the time-domain
//!   Kanai–Tajimi form ü + ((a+b)v − v̇/v) u̇ + ab v² u = g v^{3/2} η(t)
//!   (the paper's Eq. 25 written consistently).
//!
//! The left and right rails are independent realisations; the rear
//! wheelset sees the same rail as the front one L metres later,
//! u(s(t) − L). Measured profiles are read by [`crate::io::track_csv`].
//!
//! Source: Sága, Minárik, Vaško, Majko, CMES 146(3), 2026, §3.3; ORE B176.

pub mod generate;
pub mod ore;
pub mod profile;
pub mod settings;
pub mod speed;

pub use generate::{kanai_tajimi_time, spatial_filter};
pub use ore::{OreB176, Quality};
pub use profile::Profile;
pub use settings::TrackSettings;
pub use speed::SpeedProfile;
