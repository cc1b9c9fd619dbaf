//! The GPU side of BIRSM: the slice images, the light volume, their parameter buffers and bind
//! groups, built for one set of settings (rebuilt when they change) and encoded by the frame
//! recipe in [`crate::Renderer::render`].

use super::opacity::Opacity;
use super::reference::{family_irradiance_scale, fixed_point_scale, transfer_lods};
use super::{merge_cells, transfer_groups};
use super::{
    moment_aspect, moment_unit, BirsmSettings, GatherResolution, Injection, Receiver, SceneVolume,
    VolumeFilter, MOMENT_SCALE_DIVISOR,
};
use crate::passes::gbuffer::GBufferViews;
use crate::passes::rsm::RsmViews;
use crate::techniques::birsm::birsm_cube::{AmbientCube, AmbientCubePass, CubeParams, CUBE_PAD};
use crate::techniques::birsm::birsm_gather::{BirsmGatherParams, BirsmGatherPass, HalfTargets};
use crate::techniques::birsm::inject::{
    InjectParams, InjectPass, MergeGroups, MergedRsm, ReduceParams, ResolveParams, SliceImages,
};
use crate::techniques::birsm::mips::MipsPass;
use crate::techniques::birsm::propagate::{
    LightVolume, OpacityTextures, PropagateParams, PropagatePass, TransferPlanes,
};
use bytemuck::Zeroable as _;
use wgpu::util::DeviceExt;

/// The BIRSM passes, built once.
#[derive(Debug)]
pub struct BirsmPasses {
    /// Injection and resolve.
    pub inject: InjectPass,
    /// Mip chains.
    pub mips: MipsPass,
    /// Propagation transfer.
    pub propagate: PropagatePass,
    /// Ambient cube (with directional transfer).
    pub cube: AmbientCubePass,
    /// Gather.
    pub gather: BirsmGatherPass,
}

impl BirsmPasses {
    /// Builds every pipeline.
    pub fn new(device: &wgpu::Device) -> Self {
        Self {
            inject: InjectPass::new(device),
            mips: MipsPass::new(device),
            propagate: PropagatePass::new(device),
            cube: AmbientCubePass::new(device),
            gather: BirsmGatherPass::new(device),
        }
    }
}

/// Everything BIRSM allocates for one set of settings.
#[derive(Debug)]
pub struct BirsmResources {
    /// The settings these were built for.
    pub settings: BirsmSettings,
    /// RSM resolution they were built for.
    pub rsm_resolution: u32,
    /// RSM layers (light views) they were built for.
    pub rsm_layers: u32,
    /// The scene's normalized box.
    pub volume: SceneVolume,
    /// Slice images with mips.
    pub slices: SliceImages,
    /// The light volume.
    pub light: LightVolume,
    /// The scene's opacity (placeholders without occlusion).
    pub opacity: OpacityTextures,
    /// The propagation's transfer groups and their sums.
    pub planes: TransferPlanes,
    /// The ambient cube, with directional transfer.
    pub cube: Option<AmbientCube>,
    /// Its parameters per normal, and bind groups.
    cube_work: Option<([wgpu::Buffer; 6], [wgpu::BindGroup; 6])>,
    gather_params: wgpu::Buffer,
    inject_group: wgpu::BindGroup,
    /// With [`BirsmSettings::rsm_block`] = 2: the reduced RSM and its bind groups.
    merge: Option<MergeGroups>,
    resolve_groups: [wgpu::BindGroup; 6],
    mip_groups: [Vec<wgpu::BindGroup>; 6],
    moment_mip_groups: Option<[Vec<wgpu::BindGroup>; 6]>,
    propagate_groups: [wgpu::BindGroup; 6],
    gather_volume_group: wgpu::BindGroup,
    gather_frame_group: wgpu::BindGroup,
    /// The half-resolution irradiance ([`GatherResolution::Half`]) and the upsample's group;
    /// allocated either way (a sixteenth of the frame's targets), since the gather resolution can
    /// change without reallocating the light volume.
    half: (HalfTargets, wgpu::BindGroup),
    // Kept alive for the bind groups.
    _buffers: Vec<wgpu::Buffer>,
}

fn uniform(device: &wgpu::Device, label: &str, bytes: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytes,
        usage: crate::passes::PARAMS_USAGE,
    })
}

impl BirsmResources {
    /// Allocates and binds everything for `settings` (validated) over the scene box `volume`;
    /// `opacity` is the scene's for this slicing, needed with [`BirsmSettings::occlusion`].
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        passes: &BirsmPasses,
        opacity: Option<&Opacity>,
        settings: &BirsmSettings,
        volume: SceneVolume,
        rsm: RsmViews<'_>,
        gbuffer: GBufferViews<'_>,
        direct: &wgpu::TextureView,
    ) -> Self {
        let slices = SliceImages::new(device, settings);
        let light = LightVolume::new(device, settings);
        let scene_opacity = opacity.filter(|_| settings.occlusion);
        // The opacity grid's resolution, level offset and levels (unused without occlusion).
        let opacity_grid = scene_opacity.map_or([0; 4], |o| {
            let a = &o.axes[0];
            [a.resolution as u32, a.level_offset as u32, a.levels.len() as u32, 0]
        });
        let opacity = OpacityTextures::new(device, queue, scene_opacity);
        let inv = volume.size.recip();
        let scale = fixed_point_scale(rsm.resolution * rsm.resolution * rsm.layers);
        let moment_scale = scale / MOMENT_SCALE_DIVISOR;
        let (aspect, unit) = (moment_aspect(&volume), moment_unit(settings));
        let inject_params = InjectParams {
            volume_min: volume.min.extend(0.0).to_array(),
            volume_inv_size: inv.extend(0.0).to_array(),
            slices: settings.slices,
            resolution: settings.slice_resolution,
            dominant: (settings.injection == Injection::Dominant) as u32,
            rsm_resolution: rsm.resolution,
            scale: [scale, moment_scale, 0.0, 0.0],
            moments: (aspect / unit).extend(0.0).to_array(),
        };
        let inject_buffer = uniform(device, "birsm_inject_params", bytemuck::bytes_of(&inject_params));
        let resolve_buffers: [wgpu::Buffer; 6] = std::array::from_fn(|f| {
            let p = ResolveParams {
                slices: settings.slices,
                resolution: settings.slice_resolution,
                negative: (f % 2) as u32,
                axis: (f / 2) as u32,
                scale: [scale, moment_scale, unit, 0.0],
                aspect: aspect.extend(slices.sparse() as u32 as f32).to_array(),
            };
            uniform(device, "birsm_inject_resolve_params", bytemuck::bytes_of(&p))
        });
        let axis_lods: [Vec<f32>; 3] = std::array::from_fn(|a| transfer_lods(&volume, settings, a));
        let planes = TransferPlanes::new(
            device,
            settings,
            &std::array::from_fn(|a| transfer_groups(&axis_lods[a], settings)),
        );
        let lods: Vec<f32> = axis_lods.concat();
        let lods_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("birsm_propagate_lods"),
            contents: bytemuck::cast_slice(&lods),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let propagate_buffers: [wgpu::Buffer; 6] = std::array::from_fn(|f| {
            let p = PropagateParams {
                axis: (f / 2) as u32,
                negative: (f % 2) as u32,
                slices: settings.slices,
                transfers: settings.transfers,
                sizes: [
                    settings.slice_resolution,
                    settings.volume_resolution(),
                    settings.mip_levels(),
                    (f / 2) as u32 * settings.transfers,
                ],
                opacity: opacity_grid,
                groups: planes.families[f],
            };
            uniform(device, "birsm_propagate_params", bytemuck::bytes_of(&p))
        });
        let gather_params =
            uniform(device, "birsm_gather_params", bytemuck::bytes_of(&BirsmGatherParams::zeroed()));
        let rsm_views = [rsm.position, rsm.normal, rsm.flux];
        let mut buffers = vec![];
        let merge = (settings.rsm_block == 2).then(|| {
            let merged = MergedRsm::new(device, rsm.resolution, rsm.layers);
            let p = ReduceParams {
                volume_min: volume.min.extend(0.0).to_array(),
                volume_inv_size: inv.extend(0.0).to_array(),
                rsm_resolution: rsm.resolution,
                merge_cells: merge_cells(&volume, settings),
                unused0: 0,
                unused1: 0,
            };
            let reduce_buffer = uniform(device, "birsm_inject_reduce_params", bytemuck::bytes_of(&p));
            let merged_params = InjectParams { rsm_resolution: merged.resolution, ..inject_params };
            let merged_buffer =
                uniform(device, "birsm_inject_merged_params", bytemuck::bytes_of(&merged_params));
            let reduce = passes.inject.bind_reduce(device, rsm, &merged, &reduce_buffer);
            let inject = passes.inject.bind_inject(
                device,
                [&merged.position.view, &merged.normal.view, &merged.flux.view],
                &slices,
                &merged_buffer,
                &merged.position.view,
            );
            buffers.extend([reduce_buffer, merged_buffer]);
            MergeGroups { rsm: merged, reduce, inject }
        });
        let merged_view = merge.as_ref().map_or(rsm.position, |m| &m.rsm.position.view);
        let inject_group = passes.inject.bind_inject(device, rsm_views, &slices, &inject_buffer, merged_view);
        let resolve_groups =
            std::array::from_fn(|f| passes.inject.bind_resolve(device, &slices, f, &resolve_buffers[f]));
        let mip_groups = passes.mips.bind(device, &slices, &slices.flux);
        let moment_mip_groups =
            settings.directional.then(|| passes.mips.bind(device, &slices, &slices.moments));
        let propagate_groups = std::array::from_fn(|f| {
            passes.propagate.bind(
                device,
                &slices,
                &lods_buffer,
                &propagate_buffers[f],
                &light,
                &opacity,
                &planes,
                f,
            )
        });
        let cube = settings.directional.then(|| AmbientCube::new(device, settings.slices));
        let cube_work = cube.as_ref().map(|c| {
            let buffers: [wgpu::Buffer; 6] = std::array::from_fn(|_| {
                uniform(device, "birsm_cube_params", bytemuck::bytes_of(&CubeParams::zeroed()))
            });
            let groups = std::array::from_fn(|b| passes.cube.bind(device, &light, &buffers[b], c, b));
            (buffers, groups)
        });
        // With directional transfer the gather reads the ambient cube, else the families.
        let gather_volume_group = match &cube {
            Some(c) => passes.gather.bind_cube(device, &c.view),
            None => passes.gather.bind_volume(device, &light.views),
        };
        let gather_frame_group = passes.gather.bind_frame(device, gbuffer, direct, &gather_params);
        let half = half_target(device, passes, gbuffer.size);
        buffers.extend([inject_buffer, lods_buffer]);
        buffers.extend(resolve_buffers);
        buffers.extend(propagate_buffers);
        Self {
            settings: settings.clone(),
            rsm_resolution: rsm.resolution,
            rsm_layers: rsm.layers,
            volume,
            slices,
            light,
            opacity,
            planes,
            cube,
            cube_work,
            gather_params,
            inject_group,
            merge,
            resolve_groups,
            mip_groups,
            moment_mip_groups,
            propagate_groups,
            gather_volume_group,
            gather_frame_group,
            half,
            _buffers: buffers,
        }
    }

    /// Rebinds the gather to new frame targets (after a resize).
    pub fn rebind_frame(
        &mut self,
        device: &wgpu::Device,
        passes: &BirsmPasses,
        gbuffer: GBufferViews<'_>,
        direct: &wgpu::TextureView,
    ) {
        self.gather_frame_group = passes.gather.bind_frame(device, gbuffer, direct, &self.gather_params);
        self.half = half_target(device, passes, gbuffer.size);
    }

    /// Writes the gather's (and the ambient cube's) per-frame parameters: the RSM's flux scale
    /// depends on the light.
    ///
    /// `camera` is the eye's position and `pixel_angle` a pixel's footprint per unit of distance,
    /// 2·tan(fov_y/2) / height (the half-resolution upsample's tolerance).
    pub fn write_gather_params(
        &self,
        queue: &wgpu::Queue,
        flux_scale: f32,
        shadowed: bool,
        camera: glam::Vec3,
        pixel_angle: f32,
    ) {
        let scale = |a| family_irradiance_scale(&self.volume, &self.settings, a, flux_scale);
        let family_scale = [scale(0), scale(1), scale(2), 0.0];
        let hemisphere = (self.settings.receiver == Receiver::Hemisphere) as u32;
        let p = BirsmGatherParams {
            volume_min: self.volume.min.extend(0.0).to_array(),
            volume_inv_size: self.volume.size.recip().extend(0.0).to_array(),
            family_scale,
            shadowed: shadowed as u32,
            hemisphere,
            cube_pad: CUBE_PAD,
            unused: 0,
            camera: camera.extend(pixel_angle).to_array(),
        };
        queue.write_buffer(&self.gather_params, 0, bytemuck::bytes_of(&p));
        if let Some((buffers, _)) = &self.cube_work {
            for (b, buffer) in buffers.iter().enumerate() {
                let c = CubeParams {
                    family_scale,
                    aspect: moment_aspect(&self.volume).extend(0.0).to_array(),
                    cells: self.settings.slices,
                    normal: b as u32,
                    hemisphere,
                    cube_pad: CUBE_PAD,
                };
                queue.write_buffer(buffer, 0, bytemuck::bytes_of(&c));
            }
        }
    }

    /// Records the injection (clear, scatter, resolve); with mips and propagation, what the
    /// static-light cache skips.
    pub fn encode_inject(&self, encoder: &mut wgpu::CommandEncoder, passes: &BirsmPasses) {
        passes.inject.encode(
            encoder,
            &self.slices,
            (self.rsm_resolution, self.rsm_layers),
            &self.inject_group,
            self.merge.as_ref(),
            &self.resolve_groups,
        );
    }

    /// Records the mip chains.
    pub fn encode_mips(&self, encoder: &mut wgpu::CommandEncoder, passes: &BirsmPasses) {
        passes.mips.encode(encoder, &self.slices, &self.mip_groups);
        if let Some(groups) = &self.moment_mip_groups {
            passes.mips.encode(encoder, &self.slices, groups);
        }
    }

    /// Records the propagation transfer.
    pub fn encode_propagate(&self, encoder: &mut wgpu::CommandEncoder, passes: &BirsmPasses) {
        let s = &self.settings;
        passes.propagate.encode(
            encoder,
            &self.light,
            &self.planes,
            &self.propagate_groups,
            s.directional,
            s.occlusion,
        );
    }

    /// Records the ambient cube (with directional transfer; nothing without).
    pub fn encode_cube(&self, encoder: &mut wgpu::CommandEncoder, passes: &BirsmPasses) {
        if let (Some(cube), Some((_, groups))) = (&self.cube, &self.cube_work) {
            passes.cube.encode(encoder, cube, groups);
        }
    }

    /// Records the gather into `out`.
    pub fn encode_gather(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        passes: &BirsmPasses,
        out: &wgpu::TextureView,
        filter: VolumeFilter,
        resolution: GatherResolution,
    ) {
        let cubic = filter == VolumeFilter::Cubic;
        let (frame, volume) = (&self.gather_frame_group, &self.gather_volume_group);
        let half = (resolution == GatherResolution::Half).then_some((&self.half.0, &self.half.1));
        passes.gather.encode(encoder, out, frame, volume, cubic, self.cube.is_some(), half);
    }
}

/// The half-resolution targets, ⌈size/2⌉, and their upsample group.
fn half_target(
    device: &wgpu::Device,
    passes: &BirsmPasses,
    size: (u32, u32),
) -> (HalfTargets, wgpu::BindGroup) {
    let targets = HalfTargets::new(device, size);
    let group = passes.gather.bind_half(device, &targets);
    (targets, group)
}
