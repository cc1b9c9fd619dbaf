//! Per-frame uniforms: the camera and the light, with the light's shadow projection fitted to
//! the scene. `#[repr(C)]` mirrors of the WGSL structs in `shaders/camera.wgsl` and
//! `shaders/light.wgsl`.

use crate::scene::{Aabb, Camera, Light};
use glam::{Mat4, Vec3, Vec4};
use serde::{Deserialize, Serialize};

/// Shadow-map settings (part of `settings::RenderSettings`; here, beside the light uniform
/// they parameterise).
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

/// Mirror of WGSL `Camera`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CameraUniform {
    /// World to clip.
    pub view_proj: [[f32; 4]; 4],
    /// Eye position (w = 1).
    pub position: [f32; 4],
}

impl CameraUniform {
    /// The camera for a `width × height` image of a scene with `bounds`.
    pub fn new(camera: &Camera, (width, height): (u32, u32), bounds: &Aabb) -> Self {
        Self {
            view_proj: camera.view_projection(width, height, bounds).to_cols_array_2d(),
            position: camera.position.extend(1.0).to_array(),
        }
    }
}

/// The most light views (maps rendered from a light) a frame can have: a point light has six,
/// one per cube face, every other light one.
pub const MAX_LIGHT_VIEWS: usize = crate::scene::MAX_LIGHTS * 6;

/// Bytes between consecutive views in the light buffer: [`LightUniform`]'s size, a multiple of
/// every device's storage-buffer offset alignment (≤ 256), so one view can be bound alone.
pub const LIGHT_VIEW_STRIDE: u64 = 256;

/// Mirror of WGSL `Light`: one *light view*, one map drawn from a light (the light itself for a
/// directional or spot light, one cube face of a point light); see `shaders/light.wgsl` for
/// each field.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LightUniform {
    /// World to the view's clip space.
    pub view_proj: [[f32; 4]; 4],
    /// Spot or point position; w: 0 directional, 1 spot, 2 a point light's cube face.
    pub position: [f32; 4],
    /// Travel direction or spot axis.
    pub direction: [f32; 4],
    /// Irradiance or intensity.
    pub color: [f32; 4],
    /// cos cutoff, cos beam, cutoff (rad), 1/(cutoff − beam) or 0.
    pub spot: [f32; 4],
    /// Texel world size `a + b·d`, normal offset (texels), PCF radius.
    pub shadow: [f32; 4],
    /// 1/resolution, depth bias, RSM flux scale (see [`LightUniform::flux_scale`]).
    pub shadow2: [f32; 4],
    /// Views in the frame, the light's index in the scene, the cube face (0..6, point lights).
    pub view: [f32; 4],
    /// Padding to [`LIGHT_VIEW_STRIDE`].
    pub pad: [[f32; 4]; 5],
}

/// The light's view-projection and the world size of one shadow texel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightProjection {
    /// World to the light's clip space (wgpu depth range `[0, 1]`).
    pub view_proj: Mat4,
    /// The whole (square) map spans `extent_a + extent_b·d` in world units at distance `d` from
    /// the light: `extent_a` for orthographic maps, `extent_b = 2·tan(half-angle)` for spots.
    pub extent_a: f32,
    /// See `extent_a`.
    pub extent_b: f32,
}

/// A unit vector not parallel to `d`, to build a look-at frame along `d`.
fn any_up(d: Vec3) -> Vec3 {
    if d.y.abs() > 0.99 {
        Vec3::Z
    } else {
        Vec3::Y
    }
}

/// The six cube faces of a point light: view axis and up (shaders/light.wgsl `cube_face` picks
/// them in this order).
const CUBE_FACES: [(Vec3, Vec3); 6] = [
    (Vec3::X, Vec3::Y),
    (Vec3::NEG_X, Vec3::Y),
    (Vec3::Y, Vec3::Z),
    (Vec3::NEG_Y, Vec3::Z),
    (Vec3::Z, Vec3::Y),
    (Vec3::NEG_Z, Vec3::Y),
];

impl LightProjection {
    /// Directional: an orthographic box around `bounds` looking along the light.
    /// Spot: a perspective frustum of half-angle `cutoff` whose depth range encloses `bounds`.
    /// Point: the first cube face (see [`LightProjection::views`]).
    pub fn fit(light: &Light, bounds: &Aabb) -> Self {
        Self::views(light, bounds)[0]
    }

    /// The light's views: one for a directional or spot light; six 90° frusta for a point
    /// light (+x, −x, +y, −y, +z, −z), which tile the sphere of directions exactly, so every
    /// direction from the light falls in one face (the RSM counts each texel once).
    pub fn views(light: &Light, bounds: &Aabb) -> Vec<Self> {
        let center = bounds.center();
        let radius = (bounds.size().length() * 0.5).max(1e-6);
        let perspective = |position: Vec3, axis: Vec3, up: Vec3, half: f32| {
            let view = Mat4::look_at_rh(position, position + axis, up);
            let far = bounds.corners().iter().map(|c| c.distance(position)).fold(0.0, f32::max) * 1.01;
            let near = (far * 1e-3).max(1e-6);
            let proj = Mat4::perspective_rh(2.0 * half, 1.0, near, far);
            Self { view_proj: proj * view, extent_a: 0.0, extent_b: 2.0 * half.tan() }
        };
        match light {
            Light::Directional(d) => {
                let eye = center - d.direction * (2.0 * radius);
                let view = Mat4::look_at_rh(eye, center, any_up(d.direction));
                let mut lo = Vec3::splat(f32::MAX);
                let mut hi = Vec3::splat(f32::MIN);
                for c in bounds.corners() {
                    let p = view.transform_point3(c);
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
                // Square texels (flux per texel is then E·side², see passes/rsm), and a small
                // margin that keeps surfaces on the box's faces inside the map.
                let side = (hi.x - lo.x).max(hi.y - lo.y) * 1.02;
                let mid = (lo + hi) * 0.5;
                let (x0, x1) = (mid.x - side * 0.5, mid.x + side * 0.5);
                let (y0, y1) = (mid.y - side * 0.5, mid.y + side * 0.5);
                let depth_margin = (hi.z - lo.z) * 0.01 + 1e-6;
                // View space looks down −z: near = −hi.z, far = −lo.z.
                let proj = Mat4::orthographic_rh(x0, x1, y0, y1, -hi.z - depth_margin, -lo.z + depth_margin);
                vec![Self { view_proj: proj * view, extent_a: side, extent_b: 0.0 }]
            }
            // One degree of margin so the cone's edge is not at the map's border.
            Light::Spot(s) => vec![perspective(
                s.position,
                s.direction,
                any_up(s.direction),
                (s.cutoff_deg + 1.0).min(89.0).to_radians(),
            )],
            Light::Point(p) => CUBE_FACES
                .iter()
                .map(|&(axis, up)| perspective(p.position, axis, up, std::f32::consts::FRAC_PI_4))
                .collect(),
        }
    }
}

/// How many views `lights` have (see [`LightProjection::views`]).
pub fn view_count(lights: &[Light]) -> usize {
    lights.iter().map(|l| if matches!(l, Light::Point(_)) { 6 } else { 1 }).sum()
}

impl LightUniform {
    /// The views of `lights` (in order; a point light's six faces in a row) with their
    /// projections fitted to `bounds`, for light-view maps (shadow maps or RSMs) of
    /// `resolution²` texels. All views store RSM flux with one scale, the smallest of theirs,
    /// so the techniques that sum the RSM's texels need no per-view factor.
    pub fn views(lights: &[Light], bounds: &Aabb, resolution: u32, shadow: &ShadowSettings) -> Vec<Self> {
        let res = resolution as f32;
        let mut views = Vec::with_capacity(view_count(lights));
        for (index, light) in lights.iter().enumerate() {
            let (position, direction, color, spot) = match light {
                Light::Directional(d) => {
                    (Vec4::ZERO, d.direction.extend(0.0), d.irradiance.extend(0.0), Vec4::ZERO)
                }
                Light::Spot(s) => {
                    let cutoff = s.cutoff_deg.to_radians();
                    let beam = s.beam_width_deg.to_radians();
                    let inv = if cutoff > beam { 1.0 / (cutoff - beam) } else { 0.0 };
                    (
                        s.position.extend(1.0),
                        s.direction.extend(0.0),
                        s.intensity.extend(0.0),
                        Vec4::new(cutoff.cos(), beam.cos(), cutoff, inv),
                    )
                }
                // A "cone" no direction falls outside: falloff 1 (shaders/light.wgsl).
                Light::Point(p) => (
                    p.position.extend(2.0),
                    Vec4::ZERO,
                    p.intensity.extend(0.0),
                    Vec4::new(-2.0, -2.0, 0.0, 0.0),
                ),
            };
            for (face, proj) in LightProjection::views(light, bounds).into_iter().enumerate() {
                views.push(Self {
                    view_proj: proj.view_proj.to_cols_array_2d(),
                    position: position.to_array(),
                    direction: direction.to_array(),
                    color: color.to_array(),
                    spot: spot.to_array(),
                    shadow: [
                        proj.extent_a / res,
                        proj.extent_b / res,
                        shadow.normal_offset,
                        shadow.pcf_radius as f32,
                    ],
                    // A tiny constant bias in NDC on top of the normal offset and the raster
                    // slope bias.
                    shadow2: [1.0 / res, 1e-5, flux_scale(light, &proj, res), 0.0],
                    view: [0.0, index as f32, face as f32, 0.0],
                    pad: [[0.0; 4]; 5],
                });
            }
        }
        let count = views.len() as f32;
        let scale = views.iter().map(|v| v.shadow2[2]).fold(f32::MAX, f32::min);
        for v in &mut views {
            v.shadow2[2] = scale;
            v.view[0] = count;
        }
        views
    }

    /// The single view of a directional or spot light (the first face of a point light).
    pub fn new(light: &Light, bounds: &Aabb, resolution: u32, shadow: &ShadowSettings) -> Self {
        Self::views(std::slice::from_ref(light), bounds, resolution, shadow)[0]
    }
}

/// The factor the RSM stores flux with, `1 / (largest flux one texel can have)`, so that stored
/// values stay below 1 whatever the light's units: half floats then keep their full relative
/// precision and never overflow. The gather divides it out.
fn flux_scale(light: &Light, proj: &LightProjection, res: f32) -> f32 {
    let max_flux = match light {
        Light::Directional(d) => d.irradiance.max_element() * (proj.extent_a / res).powi(2),
        // The largest texel solid angle is the central one, Δ².
        Light::Spot(s) => s.intensity.max_element() * (proj.extent_b / res).powi(2),
        Light::Point(p) => p.intensity.max_element() * (proj.extent_b / res).powi(2),
    };
    if max_flux > 0.0 && max_flux.is_finite() {
        1.0 / max_flux
    } else {
        1.0
    }
}

impl LightUniform {
    /// The RSM flux scale this uniform was built with: stored flux = physical flux × scale.
    pub fn flux_scale(&self) -> f32 {
        self.shadow2[2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{DirectionalLight, SpotLight};

    fn unit_box() -> Aabb {
        Aabb { min: Vec3::new(-1.0, 0.0, -2.0), max: Vec3::new(3.0, 2.0, 1.0) }
    }

    #[test]
    fn directional_fit_contains_the_scene() {
        let light = Light::Directional(DirectionalLight {
            direction: Vec3::new(0.3, -1.0, 0.2).normalize(),
            irradiance: Vec3::ONE,
        });
        let p = LightProjection::fit(&light, &unit_box());
        for c in unit_box().corners() {
            let ndc = p.view_proj.project_point3(c);
            assert!(ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0 && ndc.z > 0.0 && ndc.z < 1.0, "{c} → {ndc}");
        }
    }

    /// Every direction from a point light falls in exactly one of its six faces' frusta (u, v
    /// in [0, 1)), so the RSM counts each texel of the sphere once.
    #[test]
    fn a_point_lights_faces_tile_every_direction_once() {
        use crate::scene::PointLight;
        let p = PointLight { position: Vec3::new(1.0, 1.0, -0.5), intensity: Vec3::ONE };
        let faces = LightProjection::views(&Light::Point(p), &unit_box());
        assert_eq!(faces.len(), 6);
        let mut seed = 12345u32;
        let mut rand = || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f32 / (1 << 24) as f32 * 2.0 - 1.0
        };
        for _ in 0..2000 {
            let d = Vec3::new(rand(), rand(), rand()).normalize_or(Vec3::X);
            let x = p.position + 0.7 * d;
            let inside = faces
                .iter()
                .filter(|f| {
                    let clip = f.view_proj * x.extend(1.0);
                    if clip.w <= 0.0 {
                        return false;
                    }
                    let ndc = clip.truncate() / clip.w;
                    let uv = glam::Vec2::new(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
                    uv.cmpge(glam::Vec2::ZERO).all() && uv.cmplt(glam::Vec2::ONE).all() && ndc.z <= 1.0
                })
                .count();
            assert_eq!(inside, 1, "direction {d} lies in {inside} faces");
        }
        // One flux scale for every view, the smallest; the view count in each.
        let s = SpotLight {
            position: Vec3::new(1.0, 1.9, 0.0),
            direction: Vec3::NEG_Y,
            intensity: Vec3::splat(50.0),
            cutoff_deg: 40.0,
            beam_width_deg: 30.0,
        };
        let views =
            LightUniform::views(&[Light::Point(p), Light::Spot(s)], &unit_box(), 64, &Default::default());
        assert_eq!(views.len(), 7);
        assert!(views.iter().all(|v| v.view[0] == 7.0 && v.shadow2[2] == views[0].shadow2[2]));
        assert_eq!(views[6].view[1], 1.0, "the spot is light 1");
        let alone = LightUniform::new(&Light::Spot(s), &unit_box(), 64, &Default::default());
        assert!(views[0].shadow2[2] <= alone.shadow2[2] && views[0].shadow2[2] > 0.0);
        assert_eq!(std::mem::size_of::<LightUniform>() as u64, LIGHT_VIEW_STRIDE);
    }

    #[test]
    fn spot_fit_maps_axis_to_centre_and_cone_inside() {
        let s = SpotLight {
            position: Vec3::new(1.0, 1.9, 0.0),
            direction: Vec3::new(0.2, -1.0, 0.1).normalize(),
            intensity: Vec3::ONE,
            cutoff_deg: 40.0,
            beam_width_deg: 30.0,
        };
        let p = LightProjection::fit(&Light::Spot(s), &unit_box());
        let on_axis = p.view_proj.project_point3(s.position + s.direction);
        assert!(on_axis.x.abs() < 1e-5 && on_axis.y.abs() < 1e-5);
        // A direction on the cone's edge lands inside the map, near its border.
        let edge = glam::Quat::from_axis_angle(s.direction.any_orthonormal_vector(), 40f32.to_radians())
            * s.direction;
        let ndc = p.view_proj.project_point3(s.position + edge);
        let r = ndc.x.hypot(ndc.y);
        assert!(r < 1.0 && r > 0.9, "cone edge at NDC radius {r}");
    }
}
