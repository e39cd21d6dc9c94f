//! Geometry and inertia of the 7-DOF vehicle (docs/model.md §3; paper §3).

use crate::error::{Error, Result};

/// Vehicle geometry and inertia. Axes: x forward, y up, lateral positive to
/// the left; bogie 1 (rear) at x = −a₁, bogie 2 (front) at x = +a₂.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// Distance of the rear bogie behind the body's centre a₁ (m). Default 12.
    pub a1_m: f64,
    /// Distance of the front bogie ahead of the centre a₂ (m). Default 12.5.
    pub a2_m: f64,
    /// Half track of the body–bogie spring seats c₁ (m). Default 1.
    pub c1_m: f64,
    /// Half track of the bogie–wheel spring seats c₂ (m). Default 1.
    pub c2_m: f64,
    /// Body mass m_C (kg). Default 16 100.
    pub body_mass_kg: f64,
    /// Body pitch inertia J_pitch (kg m²). Default 787 570.
    pub body_pitch_inertia_kgm2: f64,
    /// Body roll inertia J_roll (kg m²). Default 13 700.
    pub body_roll_inertia_kgm2: f64,
    /// Mass of each bogie m₁ = m₂ (kg). Default 3050.
    pub bogie_mass_kg: f64,
    /// Roll inertia of each bogie J₁ = J₂ (kg m²). Default 1230.
    pub bogie_roll_inertia_kgm2: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        VehicleParams {
            a1_m: 12.0,
            a2_m: 12.5,
            c1_m: 1.0,
            c2_m: 1.0,
            body_mass_kg: 16_100.0,
            body_pitch_inertia_kgm2: 787_570.0,
            body_roll_inertia_kgm2: 13_700.0,
            bogie_mass_kg: 3050.0,
            bogie_roll_inertia_kgm2: 1230.0,
        }
    }
}

impl VehicleParams {
    /// Distance between the wheelsets L = a₁ + a₂ (m).
    pub fn wheelbase(&self) -> f64 {
        self.a1_m + self.a2_m
    }

    /// The mass matrix diag(m_C, J_pitch, J_roll, m₁, J₁, m₂, J₂).
    pub fn mass_diagonal(&self) -> [f64; 7] {
        [
            self.body_mass_kg,
            self.body_pitch_inertia_kgm2,
            self.body_roll_inertia_kgm2,
            self.bogie_mass_kg,
            self.bogie_roll_inertia_kgm2,
            self.bogie_mass_kg,
            self.bogie_roll_inertia_kgm2,
        ]
    }

    /// Every value finite and > 0; the error names the field.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("vehicle.a1_m", self.a1_m),
            ("vehicle.a2_m", self.a2_m),
            ("vehicle.c1_m", self.c1_m),
            ("vehicle.c2_m", self.c2_m),
            ("vehicle.body_mass_kg", self.body_mass_kg),
            ("vehicle.body_pitch_inertia_kgm2", self.body_pitch_inertia_kgm2),
            ("vehicle.body_roll_inertia_kgm2", self.body_roll_inertia_kgm2),
            ("vehicle.bogie_mass_kg", self.bogie_mass_kg),
            ("vehicle.bogie_roll_inertia_kgm2", self.bogie_roll_inertia_kgm2),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(name, v, "must be finite and > 0"));
            }
        }
        Ok(())
    }
}
