//! WGSL shared between passes. WGSL has no `#include`, so a pass's module is its own file with
//! the shared pieces it names prepended ([`compose`]). `crate::gi::shader_modules` lists every
//! composed module a pipeline is built from, so that the tests validate exactly what the GPU
//! compiles.

/// Fullscreen-triangle vertex shader (`vs_main`) and its `FullscreenOut`.
pub const FULLSCREEN: &str = include_str!("fullscreen.wgsl");
/// The `Light` uniform, Mitsuba's spot profile, irradiance and PCF shadow lookup.
pub const LIGHT: &str = include_str!("light.wgsl");
/// One VPL's irradiance, `vpl_kernel()` (the RSM gather's kernel).
pub const VPL: &str = include_str!("vpl.wgsl");
/// The scene's `VertexIn`/`VertexOut` and `scene_vertex()`, for passes that rasterise it.
pub const SCENE_VERTEX: &str = include_str!("scene_vertex.wgsl");
/// Materials, the base-colour texture array, `material_colour()` and `material_cut()`.
pub const MATERIAL: &str = include_str!("material.wgsl");
/// LPV's grid parameters and spherical-harmonics helpers.
pub const LPV: &str = include_str!("lpv.wgsl");
/// `cubic_taps()`: where and with what weights eight trilinear fetches make a tricubic B-spline.
pub const CUBIC: &str = include_str!("cubic.wgsl");
/// `cube_irradiance()`: reading BIRSM's ambient-cube atlas (needs [`CUBIC`] before it).
pub const AMBIENT_CUBE: &str = include_str!("ambient_cube.wgsl");
/// `plane_share()` and friends: how much of a slice level's spread stays in BIRSM's slice plane.
pub const PLANE_SHARE: &str = include_str!("plane_share.wgsl");
/// The `Camera` uniform.
pub const CAMERA: &str = include_str!("camera.wgsl");

/// Concatenates WGSL sources in order.
pub fn compose(parts: &[&str]) -> String {
    parts.join("\n")
}

/// Creates a shader module with a label.
pub(crate) fn module(device: &wgpu::Device, label: &str, source: String) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}
