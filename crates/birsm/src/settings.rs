//! Render settings shared by all techniques, with documented defaults and ranges.
//! Technique-specific settings live beside their technique (`techniques/*.rs`).

use crate::error::{Error, Result};
use crate::techniques::birsm::{BirsmSettings, Injection, Preset, Receiver, VolumeFilter};
use crate::techniques::direct::DirectSettings;
use crate::techniques::lpv::LpvSettings;
use crate::techniques::rsm::RsmSettings;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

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

impl FromStr for Technique {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Technique::ALL.iter().copied().find(|t| t.name() == s).ok_or_else(|| {
            let known: Vec<_> = Technique::ALL.iter().map(|t| t.name()).collect();
            Error::InvalidSettings(format!("unknown technique '{s}' (available: {})", known.join(", ")))
        })
    }
}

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

impl FromStr for Tonemap {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "clamp" => Ok(Tonemap::Clamp),
            "aces" => Ok(Tonemap::Aces),
            _ => Err(Error::InvalidSettings(format!("unknown tone map '{s}' (available: clamp, aces)"))),
        }
    }
}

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

impl FromStr for IndirectOn {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "all" => Ok(IndirectOn::All),
            "shadowed" => Ok(IndirectOn::Shadowed),
            _ => Err(Error::InvalidSettings(format!(
                "unknown indirect-on mode '{s}' (available: all, shadowed)"
            ))),
        }
    }
}

/// Shadow-map settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShadowSettings {
    /// Shadow-map width and height in texels (for `direct`; RSM-based techniques shadow with the
    /// RSM's depth at `rsm.resolution`). Default 2048; range 256..=8192 and at most the
    /// device's `max_texture_dimension_2d`.
    pub resolution: u32,
    /// PCF kernel radius in texels: `(2r+1)²` bilinear comparisons. Default 1 (hard-edged,
    /// antialiased shadows); range 0..=4.
    pub pcf_radius: u32,
    /// Offset of the lookup point along the surface normal, in shadow texels, against shadow
    /// acne. Default 1.5; range 0..=8.
    pub normal_offset: f32,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        Self { resolution: 2048, pcf_radius: 1, normal_offset: 1.5 }
    }
}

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
    /// Checks every range, and the device's limits.
    pub fn validate(&self, limits: &wgpu::Limits) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidSettings(m));
        if !(self.exposure.is_finite() && (-32.0..=32.0).contains(&self.exposure)) {
            return bad(format!("exposure {} EV is not in -32..=32", self.exposure));
        }
        let s = &self.shadow;
        if !(256..=8192).contains(&s.resolution) {
            return bad(format!("shadow resolution {} is not in 256..=8192", s.resolution));
        }
        if s.resolution > limits.max_texture_dimension_2d {
            return bad(format!(
                "shadow resolution {} exceeds this device's max_texture_dimension_2d ({})",
                s.resolution, limits.max_texture_dimension_2d
            ));
        }
        if s.pcf_radius > 4 {
            return bad(format!("shadow PCF radius {} is not in 0..=4", s.pcf_radius));
        }
        if !(s.normal_offset.is_finite() && (0.0..=8.0).contains(&s.normal_offset)) {
            return bad(format!("shadow normal offset {} is not in 0..=8", s.normal_offset));
        }
        self.direct.validate()?;
        self.rsm.validate(limits)?;
        self.birsm.validate(limits)?;
        self.lpv.validate(limits)
    }

    /// These settings with a BIRSM preset applied (SPEC §2.8); other fields are kept.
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
