//! Render settings shared by all techniques, with documented defaults and ranges.
//! Technique-specific settings live beside their technique (`techniques/*.rs`).

use crate::error::{Error, Result};
pub use crate::ranges;
use crate::techniques::birsm::{BirsmSettings, GatherResolution, Injection, Preset, Receiver, VolumeFilter};
use crate::techniques::direct::DirectSettings;
use crate::techniques::lpv::LpvSettings;
use crate::techniques::rsm::RsmSettings;
pub use crate::uniforms::ShadowSettings;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The global-illumination technique a frame is rendered with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Technique {
    /// Shadow-mapped direct light plus a constant ambient term (the thesis' baseline).
    #[default]
    Direct,
    /// Reflective Shadow Maps (Dachsbacher & Stamminger 2005): the thesis' reference.
    Rsm,
    /// Bilinear Interpolated Reflective Shadow Maps: the thesis' method.
    Birsm,
    /// Light Propagation Volumes (Kaplanyan & Dachsbacher 2010): the peer.
    Lpv,
}

impl Technique {
    /// Every technique, in the order `birsm` lists them.
    pub const ALL: &'static [Technique] =
        &[Technique::Direct, Technique::Rsm, Technique::Birsm, Technique::Lpv];

    /// The name used on the command line and in settings files.
    pub fn name(self) -> &'static str {
        match self {
            Technique::Direct => "direct",
            Technique::Rsm => "rsm",
            Technique::Birsm => "birsm",
            Technique::Lpv => "lpv",
        }
    }

    /// Whether the technique renders a reflective shadow map (and uses its depth as the
    /// shadow map).
    pub fn uses_rsm(self) -> bool {
        match self {
            Technique::Direct => false,
            Technique::Rsm | Technique::Birsm | Technique::Lpv => true,
        }
    }
}

impl fmt::Display for Technique {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

crate::ranges::serde_from_str!(Technique, "technique");

/// The curve that maps exposed linear radiance to display values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Tonemap {
    /// Clip to `[0, 1]`: display value = radiance · 2^EV. What Mitsuba writes to PNG; use it when
    /// comparing images.
    #[default]
    Clamp,
    /// The ACES filmic curve (Narkowicz 2015 fit): rolls off highlights instead of clipping.
    Aces,
}

crate::ranges::serde_from_str!(Tonemap, "tone map");

/// Which camera pixels receive indirect light.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IndirectOn {
    /// Every pixel (physically right).
    #[default]
    All,
    /// Only where the direct light is shadowed, weighted by 1 − visibility: the thesis' choice.
    Shadowed,
}

crate::ranges::serde_from_str!(IndirectOn, "indirect-on mode");

/// Settings of a frame that do not belong to one technique.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RenderSettings {
    /// The GI technique. Default [`Technique::Direct`] (the CLI's default is `birsm`).
    pub technique: Technique,
    /// Exposure in EV (stops): the image is scaled by 2^EV before tone mapping. Default 0;
    /// range -32..=32. Does not affect the linear (EXR) output.
    pub exposure: f32,
    /// Tone-mapping curve. Default [`Tonemap::Clamp`].
    pub tonemap: Tonemap,
    /// Shadow map.
    pub shadow: ShadowSettings,
    /// Which pixels receive indirect light. Default [`IndirectOn::All`].
    pub indirect_on: IndirectOn,
    /// Settings of the `direct` technique.
    pub direct: DirectSettings,
    /// The reflective shadow map and the `rsm` gather.
    pub rsm: RsmSettings,
    /// The `birsm` technique.
    pub birsm: BirsmSettings,
    /// The `lpv` technique.
    pub lpv: LpvSettings,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            technique: Technique::Direct,
            exposure: 0.0,
            tonemap: Tonemap::Clamp,
            shadow: ShadowSettings::default(),
            indirect_on: IndirectOn::All,
            direct: DirectSettings::default(),
            rsm: RsmSettings::default(),
            birsm: BirsmSettings::default(),
            lpv: LpvSettings::default(),
        }
    }
}

impl RenderSettings {
    /// How many RSM texels the gather reads per pixel over `views` light views: the RSM
    /// gather's samples (every texel in its brute-force mode), BIRSM's near-field samples, else 0.
    pub fn rsm_reads_per_pixel(&self, views: usize) -> u64 {
        let per_view = match self.technique {
            Technique::Rsm if self.rsm.brute_force => (self.rsm.resolution as u64).pow(2),
            Technique::Rsm => self.rsm.samples as u64,
            Technique::Birsm if self.birsm.near_field > 0 => self.birsm.near_samples as u64,
            _ => 0,
        };
        per_view * views as u64
    }

    /// Checks every range, and the device's limits.
    pub fn validate(&self, limits: &wgpu::Limits) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidSettings(m));
        use ranges::*;
        if !(self.exposure.is_finite() && EXPOSURE.contains(&self.exposure)) {
            return bad(format!("exposure {} EV is not in {}", self.exposure, text(&EXPOSURE)));
        }
        let s = &self.shadow;
        if !SHADOW_RESOLUTION.contains(&s.resolution) {
            return bad(format!("shadow resolution {} is not in {}", s.resolution, text(&SHADOW_RESOLUTION)));
        }
        if s.resolution > limits.max_texture_dimension_2d {
            return bad(format!(
                "shadow resolution {} exceeds this device's max_texture_dimension_2d ({})",
                s.resolution, limits.max_texture_dimension_2d
            ));
        }
        if !PCF_RADIUS.contains(&s.pcf_radius) {
            return bad(format!("shadow PCF radius {} is not in {}", s.pcf_radius, text(&PCF_RADIUS)));
        }
        if !(s.normal_offset.is_finite() && NORMAL_OFFSET.contains(&s.normal_offset)) {
            return bad(format!(
                "shadow normal offset {} is not in {}",
                s.normal_offset,
                text(&NORMAL_OFFSET)
            ));
        }
        self.direct.validate()?;
        self.rsm.validate(limits)?;
        self.birsm.validate(limits)?;
        self.lpv.validate(limits)
    }

    /// These settings with a BIRSM preset applied (docs/birsm.md, "Where we differ from the thesis"); other fields are kept.
    pub fn with_preset(mut self, preset: Preset) -> Self {
        match preset {
            Preset::Default => {
                self.birsm = BirsmSettings::default();
                self.indirect_on = IndirectOn::All;
                self.rsm.resolution = RsmSettings::default().resolution;
            }
            Preset::Thesis => {
                self.birsm = BirsmSettings {
                    slices: 32,
                    transfers: 12,
                    slice_resolution: 256,
                    injection: Injection::Dominant,
                    receiver: Receiver::Cosine,
                    intensity: 1.0,
                    filter: VolumeFilter::Trilinear,
                    directional: false,
                    occlusion: false,
                    rsm_block: 1,
                    gather: GatherResolution::Full,
                    lookup_offset: 0.0,
                    own_slice: false,
                    bounces: 1,
                    near_field: 0,
                    ..BirsmSettings::default()
                };
                self.indirect_on = IndirectOn::Shadowed;
                self.rsm.resolution = 512;
            }
        }
        self
    }

    /// Resolution of the light-view depth map the direct light is shadowed with.
    pub fn shadow_map_resolution(&self) -> u32 {
        if self.technique.uses_rsm() {
            self.rsm.resolution
        } else {
            self.shadow.resolution
        }
    }
}

/// Largest accepted image side, independent of the device.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Largest accepted image area in pixels (the frame's targets take ~64 bytes per pixel).
pub const MAX_IMAGE_PIXELS: u64 = 8192 * 8192;

/// Checks an image size against [`MAX_IMAGE_SIDE`], [`MAX_IMAGE_PIXELS`] and the device.
pub fn validate_size(width: u32, height: u32, limits: &wgpu::Limits) -> Result<()> {
    let max = limits.max_texture_dimension_2d.min(MAX_IMAGE_SIDE);
    for (name, v) in [("width", width), ("height", height)] {
        if v == 0 || v > max {
            return Err(Error::InvalidSettings(format!(
                "image {name} {v} is not in 1..={max} (this device's max_texture_dimension_2d is {})",
                limits.max_texture_dimension_2d
            )));
        }
    }
    if width as u64 * height as u64 > MAX_IMAGE_PIXELS {
        return Err(Error::InvalidSettings(format!(
            "image {width}×{height} has more than {MAX_IMAGE_PIXELS} pixels"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ranges::*;

    /// A device that limits nothing but the ranges themselves.
    fn roomy() -> wgpu::Limits {
        wgpu::Limits {
            max_texture_dimension_2d: 16384,
            max_texture_dimension_3d: 2048,
            max_texture_array_layers: 2048,
            max_storage_buffer_binding_size: u64::MAX,
            max_buffer_size: u64::MAX,
            ..wgpu::Limits::default()
        }
    }

    /// Each range's ends are accepted by `validate()` and one step beyond is refused, so the
    /// constants the viewer's sliders use are exactly what `validate()` checks.
    #[test]
    fn validate_accepts_exactly_the_ranges() {
        type Set<T> = fn(&mut RenderSettings, T);
        fn check<T: Copy + std::fmt::Debug>(
            name: &str,
            range: &std::ops::RangeInclusive<T>,
            outside: [Option<T>; 2],
            set: Set<T>,
        ) {
            for v in [*range.start(), *range.end()] {
                let mut s = RenderSettings { technique: Technique::Birsm, ..Default::default() };
                set(&mut s, v);
                assert!(s.validate(&roomy()).is_ok(), "{name} = {v:?} is in {name}'s range but refused");
            }
            for v in outside.into_iter().flatten() {
                let mut s = RenderSettings::default();
                set(&mut s, v);
                assert!(s.validate(&roomy()).is_err(), "{name} = {v:?} is outside its range but accepted");
            }
        }
        check("exposure", &EXPOSURE, [Some(-32.5), Some(32.5)], |s, v| s.exposure = v);
        check("shadow resolution", &SHADOW_RESOLUTION, [Some(255), Some(8193)], |s, v| {
            s.shadow.resolution = v
        });
        check("PCF radius", &PCF_RADIUS, [None, Some(5)], |s, v| s.shadow.pcf_radius = v);
        check("normal offset", &NORMAL_OFFSET, [Some(-0.1), Some(8.1)], |s, v| s.shadow.normal_offset = v);
        check("RSM resolution", &RSM_RESOLUTION, [Some(15), Some(4097)], |s, v| s.rsm.resolution = v);
        check("RSM samples", &RSM_SAMPLES, [Some(0), Some(4097)], |s, v| s.rsm.samples = v);
        check("RSM radius", &RSM_RADIUS, [Some(0.009), Some(2.01)], |s, v| s.rsm.radius = v);
        check("RSM interpolate", &RSM_INTERPOLATE, [Some(1), Some(17)], |s, v| s.rsm.interpolate = v);
        let slices: Set<u32> = |s, v| {
            s.birsm.slices = v;
            s.birsm.transfers = v.min(8);
        };
        check("BIRSM slices", &BIRSM_SLICES, [Some(7), Some(129)], slices);
        check("BIRSM slice resolution", &BIRSM_SLICE_RESOLUTION, [Some(8), Some(1024)], |s, v| {
            s.birsm.slice_resolution = v
        });
        check("BIRSM RSM block", &BIRSM_RSM_BLOCK, [Some(0), Some(5)], |s, v| s.birsm.rsm_block = v);
        check("BIRSM RSM block", &(2..=2), [Some(3), None], |s, v| s.birsm.rsm_block = v);
        check("BIRSM lookup offset", &BIRSM_LOOKUP_OFFSET, [Some(-0.1), Some(2.1)], |s, v| {
            s.birsm.lookup_offset = v
        });
        check("BIRSM bounces", &BIRSM_BOUNCES, [Some(0), Some(5)], |s, v| s.birsm.bounces = v);
        check("BIRSM near field", &BIRSM_NEAR_FIELD, [None, Some(9)], |s, v| s.birsm.near_field = v);
        check("BIRSM near samples", &BIRSM_NEAR_SAMPLES, [Some(0), Some(1025)], |s, v| {
            s.birsm.near_samples = v
        });
        check("BIRSM intensity", &INTENSITY, [Some(-0.1), Some(100.5)], |s, v| s.birsm.intensity = v);
        check("LPV resolution", &LPV_RESOLUTION, [Some(7), Some(129)], |s, v| s.lpv.resolution = v);
        check("LPV iterations", &LPV_ITERATIONS, [None, Some(129)], |s, v| s.lpv.iterations = v);
        check("LPV intensity", &INTENSITY, [Some(-0.1), Some(100.5)], |s, v| s.lpv.intensity = v);
        assert!("raytracing".parse::<Technique>().unwrap_err().to_string().contains("`birsm`"));
        assert_eq!("shadowed".parse::<IndirectOn>().unwrap(), IndirectOn::Shadowed);
    }
}
