//! RSM's GPU resources: the sample pattern, the low-resolution irradiance of the screen-space
//! interpolation, the gather's parameters and its bind groups — everything the `rsm` technique
//! owns beside the reflective shadow map, which every RSM-based technique shares.

use super::{sample_pattern, RsmSettings};
use crate::passes::gbuffer::GBufferViews;
use crate::passes::rsm::RsmViews;
use crate::passes::rsm_gather::{LowresTargets, RsmGatherParams, RsmGatherPass, PATTERN_ROW};

/// What the `rsm` technique allocates for one RSM, settings and frame size (the sample pattern
/// lives in its bind group).
#[derive(Debug)]
pub struct RsmResources {
    /// The settings these were built for.
    pub settings: RsmSettings,
    lowres: Option<LowresTargets>,
    params: wgpu::Buffer,
    frame_group: wgpu::BindGroup,
    rsm_group: wgpu::BindGroup,
    lowres_group: Option<wgpu::BindGroup>,
}

impl RsmResources {
    /// Allocates and binds the gather of `rsm` for `settings` (validated) into a frame with
    /// `gbuffer` and the shadow mask `direct`; `light` is the light's parameter block.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pass: &RsmGatherPass,
        settings: &RsmSettings,
        rsm: RsmViews<'_>,
        light: &wgpu::Buffer,
        gbuffer: GBufferViews<'_>,
        direct: &wgpu::TextureView,
    ) -> Self {
        // A texture, not a storage buffer: lavapipe loads a storage buffer lane by lane with
        // bounds checks, which cost more than the sample's three RSM reads.
        let mut texels = sample_pattern(settings.samples, settings.radius, settings.resolution);
        let rows = texels.len().div_ceil(PATTERN_ROW as usize).max(1);
        texels.resize(rows * PATTERN_ROW as usize, [0.0; 4]);
        let pattern = crate::passes::data_texture(
            device,
            queue,
            "birsm_rsm_gather_pattern",
            wgpu::TextureFormat::Rgba32Float,
            [PATTERN_ROW, rows as u32],
            bytemuck::cast_slice(&texels),
        );
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("birsm_rsm_gather_params"),
            size: std::mem::size_of::<RsmGatherParams>() as u64,
            usage: crate::passes::PARAMS_USAGE,
            mapped_at_creation: false,
        });
        let lowres = (settings.interpolate >= 2)
            .then(|| LowresTargets::new(device, gbuffer.size, settings.interpolate));
        Self {
            settings: settings.clone(),
            frame_group: pass.bind_frame(device, gbuffer, direct, light, &params),
            rsm_group: pass.bind_rsm(device, rsm, &pattern),
            lowres_group: lowres.as_ref().map(|l| pass.bind_lowres(device, l)),
            lowres,
            params,
        }
    }

    /// Writes the gather's parameters for a frame of `size` seen from `camera_position`, a pixel
    /// covering `pixel_angle` (2·tan(fov_y/2) / height) per unit of distance.
    pub fn write_params(
        &self,
        queue: &wgpu::Queue,
        camera_position: glam::Vec3,
        pixel_angle: f32,
        size: (u32, u32),
        shadowed: bool,
    ) {
        let s = &self.settings;
        let gather = RsmGatherParams {
            samples: s.samples,
            brute_force: s.brute_force as u32,
            resolution: s.resolution,
            shadowed: shadowed as u32,
            lowres: [s.interpolate.max(1) as f32, pixel_angle, size.0 as f32, size.1 as f32],
            camera: camera_position.extend(1.0).to_array(),
        };
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&gather));
    }

    /// Records the gather into `out`.
    pub fn encode_gather(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pass: &RsmGatherPass,
        out: &wgpu::TextureView,
    ) {
        let lowres = self.lowres.as_ref().zip(self.lowres_group.as_ref());
        pass.encode(encoder, out, &self.frame_group, &self.rsm_group, lowres);
    }
}
