//! The settings of a generated track (the `[track]` table of the
//! configuration, `configs/paper.toml`), and the track they give for a ride:
//! the ORE B176 spectrum of the quality class, and the profile of the chosen
//! generator, long enough for the ride (docs/model.md §4).

use super::{kanai_tajimi_time, spatial_filter, OreB176, Profile, SpeedProfile};
use crate::error::{Error, Result};
use serde::Deserialize;

/// `[track]`: ORE B176 irregularity and its generator (the TOML keys are
/// the field names, `A_m_rad` for [`TrackSettings::big_a`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSettings {
    /// `good` (A = 4.032e-7 m rad) or `poor` (1.08e-6), or `custom` with the three values below.
    pub quality: String,
    /// Custom A (m rad).
    #[serde(rename = "A_m_rad")]
    pub big_a: Option<f64>,
    /// Custom a (rad/m).
    pub a_rad_per_m: Option<f64>,
    /// Custom b (rad/m).
    pub b_rad_per_m: Option<f64>,
    /// `spatial` (exact shaping filter in distance) or `kanai-tajimi` (the
    /// paper's time-domain form, consistent version of docs/model.md §4).
    pub generator: String,
    /// Node spacing of the spatial generator (m); paper config 0.5 m.
    pub ds_m: f64,
    /// Time step of the time-domain generator (s); paper config 0.002 s.
    pub dt_s: f64,
    /// Seed of the rails' white noise.
    pub seed: u64,
}

/// A generator's parameter named by its `[track]` key.
fn in_track_terms(e: Error) -> Error {
    match e {
        Error::Parameter { name, value, allowed } => {
            let name = match name.as_str() {
                "ds" => "[track] ds_m".to_string(),
                "dt" => "[track] dt_s".to_string(),
                _ => name,
            };
            Error::Parameter { name, value, allowed }
        }
        e => e,
    }
}

impl TrackSettings {
    /// The track spectrum of the quality class (or the custom values); the
    /// errors name the `[track]` keys.
    pub fn ore(&self) -> Result<OreB176> {
        let o = match self.quality.as_str() {
            "good" => OreB176::good(),
            "poor" => OreB176::poor(),
            "custom" => OreB176 {
                a: self.a_rad_per_m.ok_or_else(|| Error::Spec("[track] quality = \"custom\" needs a_rad_per_m".into()))?,
                b: self.b_rad_per_m.ok_or_else(|| Error::Spec("[track] quality = \"custom\" needs b_rad_per_m".into()))?,
                big_a: self.big_a.ok_or_else(|| Error::Spec("[track] quality = \"custom\" needs A_m_rad".into()))?,
            },
            q => return Err(Error::Spec(format!("[track] quality = \"{q}\": expected good, poor or custom"))),
        };
        o.validate()?;
        Ok(o)
    }

    /// Check the spectrum, the generator's name and its steps.
    pub fn validate(&self) -> Result<()> {
        self.ore()?;
        if !matches!(self.generator.as_str(), "spatial" | "kanai-tajimi") {
            return Err(Error::Spec(format!("[track] generator = \"{}\": expected spatial or kanai-tajimi", self.generator)));
        }
        for (name, v) in [("track.ds_m", self.ds_m), ("track.dt_s", self.dt_s)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(name, v, "must be finite and > 0"));
            }
        }
        Ok(())
    }

    /// The generated track for a ride of `duration` s at `speed` by a
    /// vehicle of wheelbase `wheelbase` (m): from 1 m behind the rear
    /// wheelset's start to 1 m beyond the front one's end, with the
    /// configured generator and seed. The time-domain generator starts its
    /// clock (L + 1 m)/v₀ early, so that the rear wheelset is covered.
    pub fn generate(&self, wheelbase: f64, speed: &SpeedProfile, duration: f64) -> Result<Profile> {
        let ore = self.ore()?;
        let s_end = speed.distance(duration);
        let margin = 1.0;
        let generated = if self.generator == "spatial" {
            spatial_filter(&ore, -wheelbase - margin, s_end + margin, self.ds_m, self.seed)
        } else {
            let lead = (wheelbase + margin) / speed.v0_mps;
            let shifted = SpeedProfile {
                t1_s: speed.t1_s + lead,
                t2_s: speed.t2_s + lead,
                t3_s: speed.t3_s + lead,
                t4_s: speed.t4_s + lead,
                ..*speed
            };
            kanai_tajimi_time(&ore, &shifted, -wheelbase - margin, duration + lead + 1.0, self.dt_s, self.seed)
        };
        generated.map_err(|e| Error::Input(format!("a ride of {duration} s over {:.1} km: {}", s_end / 1e3, in_track_terms(e))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> TrackSettings {
        TrackSettings {
            quality: "good".into(),
            big_a: None,
            a_rad_per_m: None,
            b_rad_per_m: None,
            generator: "spatial".into(),
            ds_m: 0.5,
            dt_s: 0.002,
            seed: 1,
        }
    }

    #[test]
    fn the_track_covers_the_ride_with_both_generators() {
        let speed = SpeedProfile::constant(20.0);
        for generator in ["spatial", "kanai-tajimi"] {
            let t = TrackSettings { generator: generator.into(), ..settings() };
            let p = t.generate(2.5, &speed, 10.0).unwrap();
            assert!(p.covers(-2.5, 200.0), "{generator}: {} … {}", p.start(), p.end());
        }
    }

    #[test]
    fn errors_name_the_track_keys() {
        let e = TrackSettings { quality: "custom".into(), ..settings() }.ore().unwrap_err().to_string();
        assert!(e.contains("[track] quality = \"custom\" needs a_rad_per_m"), "{e}");
        let e = TrackSettings { generator: "fourier".into(), ..settings() }.validate().unwrap_err().to_string();
        assert!(e.contains("[track] generator = \"fourier\""), "{e}");
        // a step too fine for the ride's length names its key
        let e = TrackSettings { ds_m: 1e-9, ..settings() }.generate(2.5, &SpeedProfile::constant(20.0), 100.0).unwrap_err();
        assert!(e.to_string().contains("[track] ds_m") && e.to_string().starts_with("a ride of 100 s"), "{e}");
    }
}
