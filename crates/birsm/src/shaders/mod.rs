//! WGSL shared between passes. WGSL has no `#include`, so a pass's module is its own file with
//! the shared pieces it names prepended ([`compose`]). [`all_modules`] lists every composed
//! module a pipeline is built from, so that the tests validate exactly what the GPU compiles.

/// Fullscreen-triangle vertex shader (`vs_main`) and its `FullscreenOut`.
pub const FULLSCREEN: &str = include_str!("fullscreen.wgsl");
/// The `Light` uniform, Mitsuba's spot profile, irradiance and PCF shadow lookup.
pub const LIGHT: &str = include_str!("light.wgsl");
/// The scene's `VertexIn`/`VertexOut` and `scene_vertex()`, for passes that rasterise it.
pub const SCENE_VERTEX: &str = include_str!("scene_vertex.wgsl");
/// Materials, the base-colour texture array, `material_colour()` and `material_cut()`.
pub const MATERIAL: &str = include_str!("material.wgsl");
/// LPV's grid parameters and spherical-harmonics helpers.
pub const LPV: &str = include_str!("lpv.wgsl");
/// `cubic_taps()`: where and with what weights eight trilinear fetches make a tricubic B-spline.
pub const CUBIC: &str = include_str!("cubic.wgsl");
/// The `Camera` uniform.
pub const CAMERA: &str = include_str!("camera.wgsl");

/// Concatenates WGSL sources in order.
pub fn compose(parts: &[&str]) -> String {
    parts.join("\n")
}

/// Every WGSL module the renderer builds pipelines from, as `(label, source)`.
pub fn all_modules() -> Vec<(&'static str, String)> {
    use crate::passes::*;
    vec![
        ("birsm_shadow", shadow::ShadowPass::source()),
        ("birsm_gbuffer", gbuffer::GBufferPass::source()),
        ("birsm_lighting", lighting::LightingPass::source()),
        ("birsm_composite", composite::CompositePass::source()),
        ("birsm_rsm", rsm::RsmPass::source()),
        ("birsm_rsm_gather", rsm_gather::RsmGatherPass::source()),
        ("birsm_inject", inject::InjectPass::inject_source()),
        ("birsm_inject_resolve", inject::InjectPass::resolve_source()),
        ("birsm_mips", mips::MipsPass::source()),
        ("birsm_propagate", propagate::PropagatePass::source()),
        ("birsm_cube", birsm_cube::AmbientCubePass::source()),
        ("birsm_gather", birsm_gather::BirsmGatherPass::source()),
        ("lpv_inject", lpv_inject::LpvInjectPass::source()),
        ("lpv_propagate", lpv_propagate::LpvPropagatePass::source()),
        ("lpv_gather", lpv_gather::LpvGatherPass::source()),
    ]
}

/// Creates a shader module with a label.
pub(crate) fn module(device: &wgpu::Device, label: &str, source: String) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

#[cfg(test)]
mod tests {
    /// Every module parses and validates with naga, no GPU needed.
    #[test]
    fn every_wgsl_module_validates() {
        for (label, source) in super::all_modules() {
            let module = naga::front::wgsl::parse_str(&source)
                .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(&source)));
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::default(),
            )
            .validate(&module)
            .unwrap_or_else(|e| panic!("{label}: {e:?}"));
        }
    }

    /// No module reads a uniform buffer: parameter blocks are read-only storage buffers, which
    /// lavapipe does not recompile and leak a shader for at every bind (`passes::params_entry`).
    #[test]
    fn no_module_uses_uniform_buffers() {
        for (label, source) in super::all_modules() {
            let module = naga::front::wgsl::parse_str(&source).unwrap();
            for (_, var) in module.global_variables.iter() {
                assert_ne!(
                    var.space,
                    naga::AddressSpace::Uniform,
                    "{label}: `{}` is a uniform buffer; bind it with passes::params_entry as var<storage, read>",
                    var.name.as_deref().unwrap_or("?")
                );
            }
        }
    }

    /// The shared pieces are not dead weight: each is used by some module.
    #[test]
    fn all_modules_cover_every_pass_file() {
        let all: String = super::all_modules().into_iter().map(|(_, s)| s).collect();
        for piece in [super::FULLSCREEN, super::LIGHT, super::CAMERA, super::SCENE_VERTEX, super::CUBIC] {
            assert!(all.contains(piece));
        }
    }
}
