//! What each setting accepts: every numeric range in one place — `validate()` checks against
//! these, the viewer's sliders and combos span them, the fields' docs quote them — and
//! `serde_from_str!`, which parses a settings enum from its serde names. A leaf module: the
//! techniques' settings and `settings::RenderSettings` both use it.

use std::ops::RangeInclusive;

/// `RenderSettings::exposure`, EV.
pub const EXPOSURE: RangeInclusive<f32> = -32.0..=32.0;
/// `ShadowSettings::resolution`, texels (and at most the device's 2D limit).
pub const SHADOW_RESOLUTION: RangeInclusive<u32> = 256..=8192;
/// `ShadowSettings::pcf_radius`, texels.
pub const PCF_RADIUS: RangeInclusive<u32> = 0..=4;
/// `ShadowSettings::normal_offset`, texels.
pub const NORMAL_OFFSET: RangeInclusive<f32> = 0.0..=8.0;
/// `RsmSettings::resolution`, texels (and at most the device's 2D limit).
pub const RSM_RESOLUTION: RangeInclusive<u32> = 16..=4096;
/// `RsmSettings::samples` per pixel.
pub const RSM_SAMPLES: RangeInclusive<u32> = 1..=4096;
/// `RsmSettings::radius`, of the RSM's width.
pub const RSM_RADIUS: RangeInclusive<f32> = 0.01..=2.0;
/// `RsmSettings::interpolate` when on (0 is off; 1 is refused).
pub const RSM_INTERPOLATE: RangeInclusive<u32> = 2..=16;
/// `BirsmSettings::slices` N (transfers T are 1..=N).
pub const BIRSM_SLICES: RangeInclusive<u32> = 8..=128;
/// `BirsmSettings::slice_resolution` R, a power of two.
pub const BIRSM_SLICE_RESOLUTION: RangeInclusive<u32> = 16..=512;
/// `BirsmSettings::rsm_block`, a power of two: 1 (every texel), 2 or 4 (B × B blocks merged).
pub const BIRSM_RSM_BLOCK: RangeInclusive<u32> = 1..=4;
/// `BirsmSettings::bounces`: 1 (one bounce) to 4.
pub const BIRSM_BOUNCES: RangeInclusive<u32> = 1..=4;
/// BIRSM near field K (0 = off; at most the transfers T).
pub const BIRSM_NEAR_FIELD: RangeInclusive<u32> = 0..=8;
/// BIRSM near-field samples per pixel and light view.
pub const BIRSM_NEAR_SAMPLES: RangeInclusive<u32> = 1..=1024;
/// `BirsmSettings::lookup_offset`, cells along the receiver's normal.
pub const BIRSM_LOOKUP_OFFSET: RangeInclusive<f32> = 0.0..=2.0;
/// `BirsmSettings::intensity` and `LpvSettings::intensity`.
pub const INTENSITY: RangeInclusive<f32> = 0.0..=100.0;
/// `LpvSettings::resolution`, cells per side.
pub const LPV_RESOLUTION: RangeInclusive<u32> = 8..=128;
/// `LpvSettings::iterations`.
pub const LPV_ITERATIONS: RangeInclusive<u32> = 0..=128;

/// `a..=b` as text, for error messages.
pub fn text<T: std::fmt::Display>(r: &RangeInclusive<T>) -> String {
    format!("{}..={}", r.start(), r.end())
}

/// `FromStr` for a settings enum from its serde derive (its `rename_all` names), so that the
/// CLI, view files and scene files spell every value the same way and no list of names is kept
/// by hand: `unknown technique 'x' (expected one of `direct`, `rsm`, …)`.
macro_rules! serde_from_str {
    ($t:ty, $what:literal) => {
        impl std::str::FromStr for $t {
            type Err = $crate::error::Error;
            fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
                use serde::de::IntoDeserializer;
                let d: serde::de::value::StrDeserializer<'_, serde::de::value::Error> = s.into_deserializer();
                <$t as serde::Deserialize>::deserialize(d).map_err(|e| {
                    let e = e.to_string();
                    let expected = e.split_once("expected ").map_or(e.as_str(), |(_, x)| x);
                    $crate::error::Error::InvalidSettings(format!(
                        "unknown {} '{s}' (expected {expected})",
                        $what
                    ))
                })
            }
        }
    };
}
pub(crate) use serde_from_str;
