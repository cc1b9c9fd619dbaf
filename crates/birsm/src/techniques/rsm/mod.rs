//! `rsm`: Reflective Shadow Maps (Dachsbacher & Stamminger, "Reflective Shadow Maps", I3D 2005),
//! the technique the thesis measured BIRSM against (its Table 6.1).
//!
//! Every RSM texel `p` is a small diffuse emitter ("virtual point light") of reflected flux
//! `Φ_p`. The irradiance at a camera pixel `x` with normal `n` is the paper's eq. (1),
//!
//! ```text
//! E(x) = Σ_p Φ_p · max(0, n_p·(x − x_p)) · max(0, n·(x_p − x)) / (π · ‖x − x_p‖⁴)
//! ```
//!
//! summed over samples of the RSM around `x`'s projection into it, and the indirect radiance is
//! `albedo/π · E`. Where we follow the paper and where we differ:
//!
//! - **Sampling pattern** (paper §3.2): samples at `(s, t) + r_max·ξ₁·(sin 2πξ₂, cos 2πξ₂)`, the
//!   same pattern for every pixel, so they are denser near the centre. We take ξ₁ = (i + ½)/N and
//!   ξ₂ = frac(i·φ) (golden ratio φ), a stratified spiral. The paper weights each sample by ξ₁²;
//!   with this pattern the density of samples is ∝ 1/r, so the area a sample stands for — and
//!   the weight that makes the sum converge to the full sum over texels — is ∝ ξ₁:
//!   `w_i = res² · 2π·r_max²·ξ₁ / N` texels. We use that (the issue's "weighted by its sample
//!   area"); [`sample_pattern`] documents it and a test checks convergence to the brute force.
//! - **1/π**: eq. (1) of the paper has no 1/π; a Lambertian emitter of flux Φ radiates the
//!   intensity Φ·cosθ/π, so we include it and the result is in physical units (Mitsuba's).
//! - **Near-field clamp**: `‖x − x_p‖²` becomes `‖x − x_p‖² + A_p/π`, where `A_p` is the texel's
//!   world area: the exact on-axis irradiance of a diffuse disc of area `A_p`. It removes the
//!   1/d² spikes in corners without changing far-field results.
//! - **Flux** is computed per texel as `albedo · E⊥ · A⊥` (directional: `A⊥` = the texel's
//!   cross-section) or `albedo · I · falloff · ω_p` (spot: `ω_p` = the texel's solid angle), so
//!   the texels' flux sums to the power the lit surfaces reflect (tested).
//! - **Screen-space interpolation** (paper §4): optional (`interpolate`), gather at 1/f
//!   resolution, interpolate bilinearly where the four low-resolution neighbours lie on the same
//!   surface (similar normal, near in world space), recompute the full gather elsewhere.
//! - **No occlusion** of indirect light, as in the paper.
//! - The paper used the RSM's depth as the shadow map; so do we for `rsm` (and the techniques
//!   built on the RSM): the direct light's shadows then have the RSM's resolution.

pub mod gpu;

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Largest RSM resolution the brute-force mode accepts: it visits every texel per pixel.
pub const MAX_BRUTE_FORCE_RESOLUTION: u32 = 128;

/// Settings of the reflective shadow map and of the `rsm` gather.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RsmSettings {
    /// RSM width and height in texels; also the shadow-map resolution of RSM-based techniques.
    /// Default 512 (the thesis'); range 16..=4096 and at most the device's 2D texture limit.
    pub resolution: u32,
    /// VPL samples per pixel. Default 400 (the paper and the thesis: fewer is visibly noisy);
    /// range 1..=4096.
    pub samples: u32,
    /// Sampling radius r_max as a fraction of the RSM's width. Default 1.0, chosen by measurement
    /// (`docs/rsm.md`: against the brute force, smaller radii lose most of the light in both
    /// built-in scenes); range (0, 2].
    pub radius: f32,
    /// Sum over every RSM texel instead of sampling: the exact RSM answer (without occlusion),
    /// to tell sampling error from the method's own. Default false; needs `resolution` ≤ 128.
    pub brute_force: bool,
    /// Screen-space interpolation factor f: gather at 1/f of the resolution on each axis and
    /// interpolate where possible. Default 0 (off); range 0 or 2..=16.
    pub interpolate: u32,
}

impl Default for RsmSettings {
    fn default() -> Self {
        Self { resolution: 512, samples: 400, radius: 1.0, brute_force: false, interpolate: 0 }
    }
}

impl RsmSettings {
    /// Checks the ranges and the device's limits.
    pub fn validate(&self, limits: &wgpu::Limits) -> Result<()> {
        use crate::ranges::*;
        let bad = |m: String| Err(Error::InvalidSettings(m));
        if !RSM_RESOLUTION.contains(&self.resolution) {
            return bad(format!("RSM resolution {} is not in {}", self.resolution, text(&RSM_RESOLUTION)));
        }
        if self.resolution > limits.max_texture_dimension_2d {
            return bad(format!(
                "RSM resolution {} exceeds this device's max_texture_dimension_2d ({})",
                self.resolution, limits.max_texture_dimension_2d
            ));
        }
        if !RSM_SAMPLES.contains(&self.samples) {
            return bad(format!("RSM samples {} is not in {}", self.samples, text(&RSM_SAMPLES)));
        }
        if !(self.radius.is_finite() && RSM_RADIUS.contains(&self.radius)) {
            return bad(format!("RSM radius {} is not in {}", self.radius, text(&RSM_RADIUS)));
        }
        if self.brute_force && self.resolution > MAX_BRUTE_FORCE_RESOLUTION {
            return bad(format!(
                "the RSM brute-force mode visits every texel per pixel and needs an RSM resolution \
                 of at most {MAX_BRUTE_FORCE_RESOLUTION}, not {}",
                self.resolution
            ));
        }
        if self.interpolate != 0 && !RSM_INTERPOLATE.contains(&self.interpolate) {
            return bad(format!(
                "RSM interpolation factor {} is not 0 (off) or in {}",
                self.interpolate,
                text(&RSM_INTERPOLATE)
            ));
        }
        Ok(())
    }
}

/// The sampling pattern, the same for every pixel: `[du, dv, weight, 0]` per sample, offsets in
/// RSM uv units (1 = the map's width), weights in texels (they sum to about π·r_max²·res², the
/// number of texels in the disc).
pub fn sample_pattern(samples: u32, radius: f32, resolution: u32) -> Vec<[f32; 4]> {
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let n = samples as f64;
    let texels = (resolution as f64).powi(2);
    (0..samples)
        .map(|i| {
            let xi1 = (i as f64 + 0.5) / n;
            let xi2 = (i as f64 * golden).fract();
            let r = radius as f64 * xi1;
            let phi = std::f64::consts::TAU * xi2;
            let weight = texels * std::f64::consts::TAU * (radius as f64).powi(2) * xi1 / n;
            [(r * phi.sin()) as f32, (r * phi.cos()) as f32, weight as f32, 0.0]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pattern_weights_cover_the_disc() {
        for (n, r, res) in [(400, 0.3, 512), (100, 1.0, 64), (1600, 0.1, 256)] {
            let p = sample_pattern(n, r, res);
            let total: f32 = p.iter().map(|s| s[2]).sum();
            let disc = std::f32::consts::PI * r * r * (res * res) as f32;
            assert!((total / disc - 1.0).abs() < 1e-3, "{total} vs {disc}");
            assert!(p.iter().all(|s| s[0].hypot(s[1]) <= r));
        }
    }

    /// Integrating a smooth function over the disc with the pattern converges as N grows.
    #[test]
    fn pattern_integrates_a_gaussian() {
        let f = |u: f32, v: f32| (-(u * u + v * v) / 0.02).exp();
        let exact = std::f32::consts::PI * 0.02 * (1.0 - (-1.0f32 / 0.02).exp());
        let err = |n| {
            let p = sample_pattern(n, 1.0, 1);
            (p.iter().map(|s| f(s[0], s[1]) * s[2]).sum::<f32>() / exact - 1.0).abs()
        };
        assert!(err(1600) < err(100) && err(1600) < 0.01, "{} {}", err(100), err(1600));
    }
}
