//! BIRSM gather (thesis §3.6, eq. 3.6): per camera pixel, reads of the six family volumes at
//! the pixel's normalized position (tricubic or trilinear) weighted by the receiver weight or,
//! with directional transfer, up to three reads of the ambient cube's atlas weighted n_a², times
//! albedo/π (`birsm_gather.wgsl`). A post-process over the G-buffer, like the RSM gather.
//!
//! Input: [`GBufferTargets`], the direct image (shadow mask), the family volumes
//! ([`super::propagate::LightVolume`]) or the ambient cube ([`super::birsm_cube::AmbientCube`]).
//! Output: indirect radiance.

use crate::passes::gbuffer::GBufferViews;
use crate::passes::{texture_entry_dim, view_entry};
use crate::shaders;

/// Mirror of WGSL `BirsmGatherParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct BirsmGatherParams {
    /// Volume minimum corner.
    pub volume_min: [f32; 4],
    /// 1 / volume size.
    pub volume_inv_size: [f32; 4],
    /// Irradiance per volume unit for slices along x, y, z.
    pub family_scale: [f32; 4],
    /// 1 = shadowed pixels only.
    pub shadowed: u32,
    /// Receiver weight: 0 = cosine max(0, −n·d) (the thesis), 1 = hemisphere (1 − n·d)/2.
    pub hemisphere: u32,
    /// The ambient cube atlas's edge cells on each side of a face's block ([`super::birsm_cube::CUBE_PAD`]).
    pub cube_pad: u32,
    /// [`BirsmSettings::lookup_offset`](crate::techniques::birsm::BirsmSettings::lookup_offset), cells.
    pub lookup_offset: f32,
    /// Camera position; w: a pixel's footprint per unit of distance, 2·tan(fov_y/2) / height.
    pub camera: [f32; 4],
    /// The near field (`near.wgsl`): x the light volume's first transfer K (0 = no near field),
    /// y samples, z sampling radius, w the factor from the RSM's stored flux to the cube's units.
    pub near: [f32; 4],
}

/// Format of the half-resolution samples: irradiance and surface plane packed into four 32-bit
/// words (`birsm_gather.wgsl` `pack_sample`).
pub const HALF_SAMPLE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;

/// Format of the half-resolution samples' near-field light, apart for its denoise.
pub const HALF_NEAR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The half-resolution samples ([`super::GatherResolution::Half`]) at ⌈size/2⌉: irradiance E
/// and the unit normal and n·x of the sample's surface, packed (`birsm_gather.wgsl`
/// `pack_sample`).
#[derive(Debug)]
pub struct HalfTargets {
    /// The packed samples.
    pub samples: crate::passes::Target,
    /// With the near field's denoise: the samples' near-field irradiance (the packed samples
    /// then hold the ambient cube's alone). 1 × 1 without the near field.
    pub near: crate::passes::Target,
    /// The packed samples with the near field's noise averaged (`fs_near_denoise`). 1 × 1
    /// without the near field.
    pub denoised: crate::passes::Target,
}

impl HalfTargets {
    /// Allocates the targets for a `size` frame, the denoise's full size only for a gather
    /// with the `near` field (whose denoise can be switched without reallocating).
    pub fn new(device: &wgpu::Device, size: (u32, u32), near: bool) -> Self {
        let low = (size.0.div_ceil(2), size.1.div_ceil(2));
        let target = |label: &str, format, size| {
            crate::passes::Target::new(device, label, size, format, crate::passes::READABLE_TARGET)
        };
        let denoise = if near { low } else { (1, 1) };
        Self {
            samples: target("birsm_gather_half_samples", HALF_SAMPLE_FORMAT, low),
            near: target("birsm_gather_half_near", HALF_NEAR_FORMAT, denoise),
            denoised: target("birsm_gather_half_denoised", HALF_SAMPLE_FORMAT, denoise),
        }
    }
}

/// The bind groups over [`HalfTargets`] ([`BirsmGatherPass::bind_half`]).
#[derive(Debug)]
pub struct HalfGroups {
    /// The upsample's over the samples.
    pub samples: wgpu::BindGroup,
    /// The upsample's over the denoised samples.
    pub denoised: wgpu::BindGroup,
    /// The denoise's over the samples and their near-field light.
    pub denoise: wgpu::BindGroup,
}

/// The gather pipeline.
#[derive(Debug)]
pub struct BirsmGatherPass {
    /// `[half][cube][cubic]`: at full or half resolution (`fs_*_half`), trilinear (`fs_trilinear`) and tricubic (`fs_cubic`) reconstruction
    /// of the family volumes, and of the ambient cube (`fs_cube_*`, with directional
    /// transfer), each its own pipeline, so that none pays for another's code (a CPU rasteriser
    /// runs both sides of a branch).
    pipelines: [[[wgpu::RenderPipeline; 2]; 2]; 2],
    /// `[half][cubic]`: the ambient-cube pipelines with the near field (`fs_cube_near_*`).
    near_pipelines: [[wgpu::RenderPipeline; 2]; 2],
    /// `[cubic]`: at half resolution, the near field apart for its denoise
    /// (`fs_cube_near_split_half_*`).
    split_pipelines: [wgpu::RenderPipeline; 2],
    /// Group 2 of the near-field pipelines: the RSM.
    pub near_layout: wgpu::BindGroupLayout,
    /// The half-resolution upsample (`fs_upsample`).
    upsample: wgpu::RenderPipeline,
    /// The near field's denoise at half resolution (`fs_near_denoise`).
    denoise: wgpu::RenderPipeline,
    /// Group 1 of the denoise: the half-resolution samples and their near-field light.
    pub denoise_layout: wgpu::BindGroupLayout,
    /// Group 1 of the upsample: the half-resolution samples.
    pub half_layout: wgpu::BindGroupLayout,
    /// Group 0: the frame.
    pub frame_layout: wgpu::BindGroupLayout,
    /// Group 1 of the family pipelines: the six family volumes and their trilinear sampler.
    pub volume_layout: wgpu::BindGroupLayout,
    /// Group 1 of the ambient-cube pipelines: the cube's atlas and the sampler.
    pub cube_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

impl BirsmGatherPass {
    /// The composed WGSL.
    pub fn source() -> String {
        shaders::compose(&[
            shaders::FULLSCREEN,
            shaders::CUBIC,
            shaders::AMBIENT_CUBE,
            shaders::LIGHT,
            shaders::VPL,
            include_str!("birsm_gather.wgsl"),
            include_str!("near.wgsl"),
        ])
    }

    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let frame_layout = crate::passes::gather_frame_layout(device, "birsm_gather_frame_layout");
        let mut volume_entries: Vec<_> =
            (0..6).map(|i| texture_entry_dim(i, fragment, wgpu::TextureViewDimension::D3, true)).collect();
        volume_entries.push(crate::passes::sampler_entry(6, fragment));
        let volume_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_gather_volume_layout"),
            entries: &volume_entries,
        });
        let cube_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_gather_cube_layout"),
            entries: &[
                crate::passes::sampler_entry(6, fragment),
                texture_entry_dim(7, fragment, wgpu::TextureViewDimension::D3, true),
            ],
        });
        let module = shaders::module(device, "birsm_gather_shader", Self::source());
        let families = [&frame_layout, &volume_layout];
        let cubes = [&frame_layout, &cube_layout];
        let filters = |label: &str, prefix: &str, layouts: &[&wgpu::BindGroupLayout]| {
            crate::passes::filter_pipelines(device, label, &module, prefix, layouts)
        };
        // The half-resolution pipelines write the samples' irradiance and planes (`targets`:
        // and, split for the denoise, the near field's light).
        let half_into = |label: &str, prefix: &str, layouts: &[&wgpu::BindGroupLayout], targets| {
            ["trilinear", "cubic"].map(|filter| {
                crate::passes::fullscreen_pipeline(
                    device,
                    &format!("{label}_{filter}_pipeline"),
                    &module,
                    &format!("{prefix}_{filter}"),
                    layouts,
                    targets,
                    &[],
                )
            })
        };
        let half = |label: &str, prefix: &str, layouts: &[&wgpu::BindGroupLayout]| {
            half_into(label, prefix, layouts, &[HALF_SAMPLE_FORMAT])
        };
        let pipelines = [
            [filters("birsm_gather", "fs", &families), filters("birsm_gather_cube", "fs_cube", &cubes)],
            [
                half("birsm_gather_half", "fs_half", &families),
                half("birsm_gather_cube_half", "fs_cube_half", &cubes),
            ],
        ];
        let near_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_gather_near_layout"),
            entries: &[
                crate::passes::layers_entry(0, fragment),
                crate::passes::layers_entry(1, fragment),
                crate::passes::layers_entry(2, fragment),
                crate::passes::texture_entry(3, fragment),
            ],
        });
        let near = [&frame_layout, &cube_layout, &near_layout];
        let near_pipelines = [
            filters("birsm_gather_cube_near", "fs_cube_near", &near),
            half("birsm_gather_cube_near_half", "fs_cube_near_half", &near),
        ];
        let half_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_gather_half_layout"),
            entries: &[crate::passes::uint_texture_entry(8, fragment)],
        });
        let upsample = crate::passes::fullscreen_pipeline(
            device,
            "birsm_gather_upsample_pipeline",
            &module,
            "fs_upsample",
            &[&frame_layout, &half_layout],
            &[crate::passes::rsm_gather::INDIRECT_FORMAT],
            &[],
        );
        let split_pipelines = half_into(
            "birsm_gather_cube_near_split_half",
            "fs_cube_near_split_half",
            &near,
            &[HALF_SAMPLE_FORMAT, HALF_NEAR_FORMAT],
        );
        let denoise_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_gather_denoise_layout"),
            entries: &[
                crate::passes::uint_texture_entry(8, fragment),
                crate::passes::texture_entry(9, fragment),
            ],
        });
        let denoise = crate::passes::fullscreen_pipeline(
            device,
            "birsm_gather_near_denoise_pipeline",
            &module,
            "fs_near_denoise",
            &[&frame_layout, &denoise_layout],
            &[HALF_SAMPLE_FORMAT],
            &[],
        );
        let sampler = crate::passes::linear_sampler(device, "birsm_gather_volume_sampler");
        Self {
            pipelines,
            near_pipelines,
            split_pipelines,
            near_layout,
            upsample,
            denoise,
            denoise_layout,
            half_layout,
            frame_layout,
            volume_layout,
            cube_layout,
            sampler,
        }
    }

    /// Group 0 over the frame.
    pub fn bind_frame(
        &self,
        device: &wgpu::Device,
        gbuffer: GBufferViews<'_>,
        direct: &wgpu::TextureView,
        params: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        crate::passes::bind_gather_frame(
            device,
            "birsm_gather_frame_bind_group",
            &self.frame_layout,
            gbuffer,
            direct,
            params,
        )
    }

    /// Group 1 of the ambient-cube pipelines over the cube's atlas.
    pub fn bind_cube(&self, device: &wgpu::Device, atlas: &wgpu::TextureView) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_gather_cube_bind_group"),
            layout: &self.cube_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::Sampler(&self.sampler) },
                view_entry(7, atlas),
            ],
        })
    }

    /// Group 1 of the family pipelines over the six family volumes.
    pub fn bind_volume(&self, device: &wgpu::Device, views: &[wgpu::TextureView; 6]) -> wgpu::BindGroup {
        let mut entries: Vec<_> = (0..6).map(|f| view_entry(f as u32, &views[f])).collect();
        entries.push(wgpu::BindGroupEntry {
            binding: 6,
            resource: wgpu::BindingResource::Sampler(&self.sampler),
        });
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_gather_volume_bind_group"),
            layout: &self.volume_layout,
            entries: &entries,
        })
    }

    /// Group 2 of the near-field pipelines: the RSM and the light views' table.
    pub fn bind_near(
        &self,
        device: &wgpu::Device,
        rsm: &crate::passes::rsm::RsmViews<'_>,
        lights: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_gather_near_bind_group"),
            layout: &self.near_layout,
            entries: &[
                view_entry(0, rsm.position),
                view_entry(1, rsm.normal),
                view_entry(2, rsm.flux),
                view_entry(3, lights),
            ],
        })
    }

    /// The groups over the half-resolution targets: the upsample's and the denoise's.
    pub fn bind_half(&self, device: &wgpu::Device, half: &HalfTargets) -> HalfGroups {
        let upsample = |label: &str, target: &crate::passes::Target| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(label),
                layout: &self.half_layout,
                entries: &[view_entry(8, &target.view)],
            })
        };
        HalfGroups {
            samples: upsample("birsm_gather_half_bind_group", &half.samples),
            denoised: upsample("birsm_gather_half_denoised_bind_group", &half.denoised),
            denoise: device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("birsm_gather_denoise_bind_group"),
                layout: &self.denoise_layout,
                entries: &[view_entry(8, &half.samples.view), view_entry(9, &half.near.view)],
            }),
        }
    }

    /// Records the gather into `out`, with the tricubic reconstruction when `cubic`, from the
    /// ambient cube (`volume` from [`Self::bind_cube`]) when `cube`; with `half`, into the
    /// half-resolution targets instead, for [`Self::encode_upsample`] (with the near field and
    /// `denoise`, its light apart, for the denoise there).
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        out: &wgpu::TextureView,
        frame: &wgpu::BindGroup,
        volume: &wgpu::BindGroup,
        cubic: bool,
        cube: bool,
        half: Option<&HalfTargets>,
        near: Option<&wgpu::BindGroup>,
        denoise: bool,
    ) {
        if let (true, Some(t), Some(near), true) = (cube, half, near, denoise) {
            let views = [&t.samples.view, &t.near.view];
            let pipeline = &self.split_pipelines[cubic as usize];
            crate::passes::draw_fullscreen(
                encoder,
                "birsm_gather_half_pass",
                pipeline,
                &[frame, volume, near],
                &views,
            );
            return;
        }
        let (label, views) = match half {
            None => ("birsm_gather_pass", vec![out]),
            Some(t) => ("birsm_gather_half_pass", vec![&t.samples.view]),
        };
        if let (true, Some(near)) = (cube, near) {
            let pipeline = &self.near_pipelines[half.is_some() as usize][cubic as usize];
            crate::passes::draw_fullscreen(encoder, label, pipeline, &[frame, volume, near], &views);
            return;
        }
        let pipeline = &self.pipelines[half.is_some() as usize][cube as usize][cubic as usize];
        crate::passes::draw_fullscreen(encoder, label, pipeline, &[frame, volume], &views);
    }

    /// Records the upsample of the half-resolution samples (their [`Self::bind_half`] groups)
    /// into `out`; with `denoise` (a gather that wrote the near field apart), first the near
    /// field's denoise into `targets.denoised`, and the upsample of that.
    pub fn encode_upsample(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        out: &wgpu::TextureView,
        frame: &wgpu::BindGroup,
        targets: &HalfTargets,
        groups: &HalfGroups,
        denoise: bool,
    ) {
        let half = if denoise {
            crate::passes::draw_fullscreen(
                encoder,
                "birsm_gather_near_denoise_pass",
                &self.denoise,
                &[frame, &groups.denoise],
                &[&targets.denoised.view],
            );
            &groups.denoised
        } else {
            &groups.samples
        };
        crate::passes::draw_fullscreen(
            encoder,
            "birsm_gather_upsample_pass",
            &self.upsample,
            &[frame, half],
            &[out],
        );
    }
}
