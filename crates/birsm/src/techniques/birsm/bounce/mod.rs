//! BIRSM bounces (docs/birsm.md "More than one bounce"; the thesis' first item of future work,
//! "Gelecek Çalışmalar"): with [`super::BirsmSettings::bounces`] B > 1, the light that bounce b
//! brings to the scene's surfaces becomes the source of bounce b + 1.
//!
//! Where the reflecting surfaces come from: a fixed set of **surface samples** ([`Surfels`]) of
//! every triangle of the scene, about [`SAMPLES_PER_CELL`] per ambient-cube cell side, each
//! with its position, normal and albedo · area, made once on the CPU when the scene loads (the
//! geometry is static; the light is not), leaving out the buried ones (under another surface or
//! inside a solid, found with one ray each, [`sample_surfaces`]). Unlike the RSM's texels they cover what the light
//! does not see — the surfaces that only indirect light reaches, which are the ones a second
//! bounce is for — and unlike the G-buffer what the camera does not see. Per bounce:
//!
//! 1. **Reflect** (`bounce.wgsl` `cs_reflect`): each sample reads bounce b's irradiance E
//!    from its ambient cube at its position and normal (as the gather would, trilinearly), and
//!    gets the flux Φ = albedo · area · E. Albedo < 1, so each bounce reflects less than it
//!    received.
//! 2. The samples are injected, mip-mapped, propagated and turned into an ambient cube by the
//!    same passes as bounce 1 (`techniques/birsm/gpu.rs` `LightStages`), on a coarser light
//!    volume ([`bounce_settings`]): half the slices, and slice images of the cube's own
//!    resolution. Light that has bounced twice is smoother than the first bounce's, and the
//!    propagation's cost grows with the cube of the slices.
//! 3. **Sum** (`sum.wgsl`): the gather reads the sum of every bounce's cube, the bounces' read
//!    trilinearly at the cells of bounce 1's.
//!
//! All of it is light-dependent work, kept by the static-light cache with the rest.

use crate::passes::{buffer_entry, dispatch, params_entry, texture_entry_dim, view_entry};
use crate::shaders;
use glam::Vec3;
use wgpu::TextureViewDimension as Dim;

/// The settings of the bounces' light volume: the main one's with half the slices (at least 8),
/// transfers reaching as far (T · N_b / N, rounded up), slice images of the cube's resolution
/// (N_b rounded up to a power of two, at most R: the cube reads the volume at its cell centres,
/// so a finer image would add cost, not detail) and the samples injected one by one.
pub fn bounce_settings(settings: &super::BirsmSettings) -> super::BirsmSettings {
    let slices = (settings.slices / 2).max(8).min(settings.slices);
    let transfers = (settings.transfers * slices).div_ceil(settings.slices).clamp(1, slices);
    let slice_resolution = slices.next_power_of_two().min(settings.slice_resolution);
    super::BirsmSettings { slices, transfers, slice_resolution, rsm_block: 1, ..settings.clone() }
}

/// Surface samples per ambient-cube cell side (their spacing is the cell's size over this):
/// 3 × 3 samples on a cell's face keep a surface's samples spread over every cell it crosses,
/// whatever the surface's offset from the grid. At most [`MAX_SURFELS`].
pub const SAMPLES_PER_CELL: f32 = 3.0;

/// Most surface samples: their textures are at most 256² (larger scenes get sparser samples).
pub const MAX_SURFELS: usize = 1 << 16;

/// The scene's surface samples, on the CPU.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfelSet {
    /// World positions.
    pub position: Vec<Vec3>,
    /// Unit normals (the side the triangle's winding faces).
    pub normal: Vec<Vec3>,
    /// Albedo (linear RGB) times the sample's area.
    pub reflectance: Vec<Vec3>,
    /// The area each sample stands for, world units².
    pub area: f32,
    /// Samples left out as buried (under or inside other geometry).
    pub buried: usize,
}

/// Samples `triangles` (with their `albedo`, one per triangle; grey 0.5 where missing, which the
/// GI refuses) about
/// `spacing` apart, at most `max`: every sample stands for the same area (the total over the
/// count), and a triangle gets as many as the running sum of areas says (so small triangles get
/// one now and then, each standing for its neighbours' area too). Within a triangle the points
/// are the plastic-number low-discrepancy sequence (R2) folded onto it: evenly spread, and the
/// same on every run. Buried samples ([`buried`]) are left out and counted: what they stand for
/// receives no light.
pub fn sample_surfaces(triangles: &[[Vec3; 3]], albedo: &[Vec3], spacing: f32, max: usize) -> SurfelSet {
    let areas: Vec<f64> =
        triangles.iter().map(|t| 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length() as f64).collect();
    let total: f64 = areas.iter().sum();
    let mut set = SurfelSet { position: vec![], normal: vec![], reflectance: vec![], area: 0.0, buried: 0 };
    if !(total > 0.0 && total.is_finite() && spacing > 0.0) {
        return set;
    }
    let count = (total / (spacing as f64).powi(2)).ceil().clamp(1.0, max as f64);
    let area = total / count;
    set.area = area as f32;
    // R2: x_i = frac(½ + i·(1/g, 1/g²)), g the plastic number.
    const G: f64 = 1.324_717_957_244_746;
    let (a1, a2) = (1.0 / G, 1.0 / (G * G));
    let grid = TriangleGrid::new(triangles);
    let eps = 1e-4 * (grid.cell * Vec3::new(grid.n[0] as f32, grid.n[1] as f32, grid.n[2] as f32)).length();
    let mut before = 0.0f64;
    for (i, t) in triangles.iter().enumerate() {
        let after = before + areas[i];
        let (first, last) = ((before / area).floor() as u64, (after / area).floor() as u64);
        before = after;
        let n = (t[1] - t[0]).cross(t[2] - t[0]);
        if areas[i] <= 0.0 || !n.is_finite() || n.length_squared() == 0.0 {
            continue;
        }
        let (n, rho) = (n.normalize(), albedo.get(i).copied().unwrap_or(Vec3::splat(0.5)));
        for k in first..last {
            if set.position.len() >= max {
                return set;
            }
            let (mut u, mut v) = ((0.5 + k as f64 * a1).fract(), (0.5 + k as f64 * a2).fract());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            let p = t[0] + (t[1] - t[0]) * u as f32 + (t[2] - t[0]) * v as f32;
            if buried(&grid, p, n, i, eps) {
                set.buried += 1;
                continue;
            }
            set.position.push(p);
            set.normal.push(n);
            set.reflectance.push(rho * set.area);
        }
    }
    set
}

/// Whether the sample at `p` on triangle `own`, facing `n`, is buried: a surface lies on it
/// (within `eps` along its normal: the floor under a block, a block's face on the floor), or
/// the first surface along its normal faces away from it (it lies inside a closed solid). Such a
/// surface receives no light, but the light volume, blind to what is inside a texel, would give
/// it some to reflect.
fn buried(grid: &TriangleGrid<'_>, p: Vec3, n: Vec3, own: usize, eps: f32) -> bool {
    match grid.first_hit(p, n, own, -eps) {
        None => false,
        Some((t, hit)) => {
            let tri = &grid.triangles[hit];
            t <= eps || (tri[1] - tri[0]).cross(tri[2] - tri[0]).dot(n) > 0.0
        }
    }
}

/// A uniform grid of triangle indices, for [`buried`]'s rays (a scene's triangles may number
/// in the hundreds of thousands).
struct TriangleGrid<'a> {
    triangles: &'a [[Vec3; 3]],
    min: Vec3,
    cell: Vec3,
    n: [i32; 3],
    cells: Vec<Vec<u32>>,
}

impl<'a> TriangleGrid<'a> {
    fn new(triangles: &'a [[Vec3; 3]]) -> Self {
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        for t in triangles.iter().flatten() {
            (lo, hi) = (lo.min(*t), hi.max(*t));
        }
        let pad = (hi - lo).max_element().max(1e-6) * 1e-3;
        let (min, size) = (lo - pad, hi - lo + 2.0 * pad);
        // About two cells per side per cube root of the triangle count.
        let per_side = (2.0 * (triangles.len() as f32).cbrt()).clamp(1.0, 64.0);
        let n = [0, 1, 2].map(|a| ((per_side * size[a] / size.max_element()).ceil() as i32).max(1));
        let cell = size / Vec3::new(n[0] as f32, n[1] as f32, n[2] as f32);
        let mut cells = vec![Vec::new(); (n[0] * n[1] * n[2]) as usize];
        for (i, t) in triangles.iter().enumerate() {
            let (a, b) = (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]));
            let (c0, c1) = (((a - min) / cell).floor(), ((b - min) / cell).floor());
            let range = |k: usize| (c0[k] as i32).clamp(0, n[k] - 1)..=(c1[k] as i32).clamp(0, n[k] - 1);
            for z in range(2) {
                for y in range(1) {
                    for x in range(0) {
                        cells[((z * n[1] + y) * n[0] + x) as usize].push(i as u32);
                    }
                }
            }
        }
        Self { triangles, min, cell, n, cells }
    }

    /// The nearest triangle but `skip` that the ray o + t·d (d unit) crosses at t ≥ `t_min`,
    /// and its t: the grid's cells walked in order (Amanatides & Woo).
    fn first_hit(&self, o: Vec3, d: Vec3, skip: usize, t_min: f32) -> Option<(f32, usize)> {
        let start = o + d * t_min;
        let mut c = [0, 1, 2].map(|a| ((start[a] - self.min[a]) / self.cell[a]).floor() as i32);
        if (0..3).any(|a| c[a] < 0 || c[a] >= self.n[a]) {
            return None;
        }
        let step = [0, 1, 2].map(|a| if d[a] >= 0.0 { 1 } else { -1 });
        let next = |a: usize, c: i32| {
            let edge = self.min[a] + (c + (step[a] > 0) as i32) as f32 * self.cell[a];
            if d[a] == 0.0 {
                f32::INFINITY
            } else {
                (edge - o[a]) / d[a]
            }
        };
        let mut t_next = [0, 1, 2].map(|a| next(a, c[a]));
        let delta = [0, 1, 2].map(|a| if d[a] == 0.0 { f32::INFINITY } else { self.cell[a] / d[a].abs() });
        let mut best: Option<(f32, usize)> = None;
        loop {
            for &i in &self.cells[((c[2] * self.n[1] + c[1]) * self.n[0] + c[0]) as usize] {
                let i = i as usize;
                if i == skip {
                    continue;
                }
                if let Some(t) = intersect(&self.triangles[i], o, d) {
                    if t >= t_min && best.is_none_or(|(b, _)| t < b) {
                        best = Some((t, i));
                    }
                }
            }
            let a = if t_next[0] < t_next[1] && t_next[0] < t_next[2] {
                0
            } else if t_next[1] < t_next[2] {
                1
            } else {
                2
            };
            if best.is_some_and(|(t, _)| t <= t_next[a]) {
                return best;
            }
            c[a] += step[a];
            if c[a] < 0 || c[a] >= self.n[a] {
                return best;
            }
            t_next[a] += delta[a];
        }
    }
}

/// Where the line o + t·d crosses triangle `t` (Möller–Trumbore), if it does.
fn intersect(t: &[Vec3; 3], o: Vec3, d: Vec3) -> Option<f32> {
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let h = d.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-12 {
        return None;
    }
    let s = o - t[0];
    let u = s.dot(h) / det;
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    if !(0.0..=1.0).contains(&u) || v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(q) / det)
}

/// The samples on the GPU: W × W texels of one layer each (`Rgba32Float`), read by the reflect
/// pass and, with its flux, by the injection as an RSM of one light view.
#[derive(Debug)]
pub struct Surfels {
    /// Samples per side, W.
    pub width: u32,
    /// Samples.
    pub count: u32,
    /// World position, w = 1 on a sample (0 in the texels past the last).
    pub position: SurfelTexture,
    /// Unit normal.
    pub normal: SurfelTexture,
    /// Albedo · area (rgb).
    pub reflectance: SurfelTexture,
    /// Reflected flux × the RSM's flux scale (rgb), written by the reflect pass each bounce.
    pub flux: SurfelTexture,
}

/// One texture of [`Surfels`] and its `D2Array` view.
#[derive(Debug)]
pub struct SurfelTexture {
    /// The texture.
    pub texture: wgpu::Texture,
    /// Its view.
    pub view: wgpu::TextureView,
}

impl Surfels {
    /// Uploads `set`.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, set: &SurfelSet) -> Self {
        let count = set.position.len();
        let width = ((count as f64).sqrt().ceil() as u32).max(1);
        let texture = |label: &str, texels: Option<Vec<[f32; 4]>>| {
            let mut usage = wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST;
            if texels.is_none() {
                // Written by the reflect pass; read back by tests.
                usage |= wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::COPY_SRC;
            }
            let texture = crate::passes::texture_2d(
                device,
                label,
                (width, width),
                1,
                wgpu::TextureFormat::Rgba32Float,
                usage,
            );
            if let Some(mut texels) = texels {
                texels.resize((width * width) as usize, [0.0; 4]);
                queue.write_texture(
                    texture.as_image_copy(),
                    bytemuck::cast_slice(&texels),
                    wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(16 * width),
                        rows_per_image: None,
                    },
                    wgpu::Extent3d { width, height: width, depth_or_array_layers: 1 },
                );
            }
            let view = texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some(&format!("{label}_view")),
                dimension: Some(Dim::D2Array),
                ..Default::default()
            });
            SurfelTexture { texture, view }
        };
        let with = |v: &[Vec3], w: f32| Some(v.iter().map(|p| p.extend(w).to_array()).collect());
        Self {
            width,
            count: count as u32,
            position: texture("birsm_surfel_position", with(&set.position, 1.0)),
            normal: texture("birsm_surfel_normal", with(&set.normal, 0.0)),
            reflectance: texture("birsm_surfel_reflectance", with(&set.reflectance, 0.0)),
            flux: texture("birsm_surfel_flux", None),
        }
    }

    /// The samples as the injection reads an RSM: position, normal, flux.
    pub fn vpls(&self) -> crate::passes::rsm::RsmViews<'_> {
        crate::passes::rsm::RsmViews {
            position: &self.position.view,
            normal: &self.normal.view,
            flux: &self.flux.view,
            resolution: self.width,
            layers: 1,
        }
    }
}

/// Mirror of WGSL `BounceParams`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct BounceParams {
    /// World position of normalized (0, 0, 0).
    pub volume_min: [f32; 4],
    /// 1 / the volume's size.
    pub volume_inv_size: [f32; 4],
    /// x: stored flux per unit of albedo · area · cube irradiance.
    pub scale: [f32; 4],
    /// Samples per side W.
    pub width: u32,
    /// The atlas's edge cells P.
    pub cube_pad: u32,
    /// [`BirsmSettings::lookup_offset`](crate::techniques::birsm::BirsmSettings::lookup_offset), cells.
    pub lookup_offset: f32,
    /// Padding.
    pub unused: u32,
}

/// The reflect and sum pipelines.
#[derive(Debug)]
pub struct BouncePass {
    reflect: wgpu::ComputePipeline,
    reflect_layout: wgpu::BindGroupLayout,
    sum: wgpu::ComputePipeline,
    sum_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

impl BouncePass {
    /// The reflect pass's WGSL.
    pub fn reflect_source() -> String {
        shaders::compose(&[shaders::CUBIC, shaders::AMBIENT_CUBE, include_str!("bounce.wgsl")])
    }

    /// The sum pass's WGSL.
    pub fn sum_source() -> String {
        shaders::compose(&[shaders::CUBIC, shaders::AMBIENT_CUBE, include_str!("sum.wgsl")])
    }

    /// Builds both pipelines.
    pub fn new(device: &wgpu::Device) -> Self {
        let compute = wgpu::ShaderStages::COMPUTE;
        let storage = |binding, format, view_dimension| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: compute,
            ty: wgpu::BindingType::StorageTexture {
                access: wgpu::StorageTextureAccess::WriteOnly,
                format,
                view_dimension,
            },
            count: None,
        };
        let reflect_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_bounce_reflect_layout"),
            entries: &[
                crate::passes::layers_entry(0, compute),
                crate::passes::layers_entry(1, compute),
                crate::passes::layers_entry(2, compute),
                texture_entry_dim(3, compute, Dim::D3, true),
                crate::passes::sampler_entry(4, compute),
                params_entry(5, compute),
                storage(6, wgpu::TextureFormat::Rgba32Float, Dim::D2Array),
            ],
        });
        let sum_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("birsm_bounce_sum_layout"),
            entries: &[
                texture_entry_dim(0, compute, Dim::D3, false),
                texture_entry_dim(1, compute, Dim::D3, true),
                crate::passes::sampler_entry(2, compute),
                storage(3, super::propagate::VOLUME_FORMAT, Dim::D3),
            ],
        });
        let reflect_module = shaders::module(device, "birsm_bounce_reflect_shader", Self::reflect_source());
        let sum_module = shaders::module(device, "birsm_bounce_sum_shader", Self::sum_source());
        Self {
            reflect: crate::passes::compute_pipeline(
                device,
                "birsm_bounce_reflect_pipeline",
                &reflect_module,
                "cs_reflect",
                &reflect_layout,
            ),
            sum: crate::passes::compute_pipeline(
                device,
                "birsm_bounce_sum_pipeline",
                &sum_module,
                "cs_sum",
                &sum_layout,
            ),
            reflect_layout,
            sum_layout,
            sampler: crate::passes::linear_sampler(device, "birsm_bounce_sampler"),
        }
    }

    /// Bind group of the reflection of `cube`'s light by `surfels`.
    pub fn bind_reflect(
        &self,
        device: &wgpu::Device,
        surfels: &Surfels,
        cube: &wgpu::TextureView,
        params: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_bounce_reflect_bind_group"),
            layout: &self.reflect_layout,
            entries: &[
                view_entry(0, &surfels.position.view),
                view_entry(1, &surfels.normal.view),
                view_entry(2, &surfels.reflectance.view),
                view_entry(3, cube),
                wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::Sampler(&self.sampler) },
                buffer_entry(5, params),
                view_entry(6, &surfels.flux.view),
            ],
        })
    }

    /// Bind group of `total_out = total_in + bounce` (`total_in` and `total_out` of one size,
    /// `bounce` of any).
    pub fn bind_sum(
        &self,
        device: &wgpu::Device,
        total_in: &wgpu::TextureView,
        bounce: &wgpu::TextureView,
        total_out: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("birsm_bounce_sum_bind_group"),
            layout: &self.sum_layout,
            entries: &[
                view_entry(0, total_in),
                view_entry(1, bounce),
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&self.sampler) },
                view_entry(3, total_out),
            ],
        })
    }

    /// Records the reflection.
    pub fn encode_reflect(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        surfels: &Surfels,
        group: &wgpu::BindGroup,
    ) {
        let g = surfels.width.div_ceil(8);
        dispatch(encoder, "birsm_bounce_reflect_pass", &self.reflect, &[(group, [g, g, 1])]);
    }

    /// Records a sum into an atlas of `size` texels.
    pub fn encode_sum(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        size: wgpu::Extent3d,
        group: &wgpu::BindGroup,
    ) {
        let work = [size.width.div_ceil(4), size.height.div_ceil(4), size.depth_or_array_layers.div_ceil(4)];
        dispatch(encoder, "birsm_bounce_sum_pass", &self.sum, &[(group, work)]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The samples cover every triangle in proportion to its area, stand for the whole area,
    /// carry their triangle's normal and albedo, and lie on it.
    #[test]
    fn samples_cover_the_surfaces_in_proportion_to_their_area() {
        // A 4 × 1 floor (two triangles, facing +y) and a 1 × 1 wall (facing +z).
        let floor = [
            [Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0), Vec3::new(4.0, 0.0, 1.0)],
            [Vec3::ZERO, Vec3::new(4.0, 0.0, 1.0), Vec3::new(4.0, 0.0, 0.0)],
        ];
        let wall = [[Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 0.0)]; 1];
        let wall2 = [[Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)]; 1];
        let triangles: Vec<_> = floor.iter().chain(&wall).chain(&wall2).copied().collect();
        let albedo = [Vec3::splat(0.5), Vec3::splat(0.5), Vec3::X, Vec3::X];
        let set = sample_surfaces(&triangles, &albedo, 0.05, MAX_SURFELS);
        assert_eq!(set.position.len(), 2000);
        assert!((set.area * set.position.len() as f32 - 5.0).abs() < 1e-3);
        let on_floor = set.normal.iter().filter(|n| n.y > 0.99).count();
        let on_wall = set.normal.iter().filter(|n| n.z > 0.99).count();
        assert_eq!((on_floor, on_wall), (1600, 400), "4 : 1 by area");
        for ((p, n), r) in set.position.iter().zip(&set.normal).zip(&set.reflectance) {
            if n.y > 0.99 {
                assert!(p.y.abs() < 1e-6 && (0.0..=4.0).contains(&p.x) && (0.0..=1.0).contains(&p.z));
                assert!((*r - Vec3::splat(0.5 * set.area)).length() < 1e-6);
            } else {
                assert!(p.z.abs() < 1e-6 && (0.0..=1.0).contains(&p.x) && (0.0..=1.0).contains(&p.y));
                assert!((*r - Vec3::X * set.area).length() < 1e-6);
            }
        }
        // Evenly spread: each quarter of the floor holds a quarter of its samples (±2 %).
        for q in 0..4 {
            let n = set.position.iter().filter(|p| p.y.abs() < 1e-6 && (p.x as usize).min(3) == q).count();
            assert!((392..=408).contains(&n), "quarter {q} of the floor has {n} of 1600 samples");
        }
        // Nothing is buried in an open floor and wall.
        assert_eq!(set.buried, 0);
        // Capped, the samples stand for more area each.
        let few = sample_surfaces(&triangles, &albedo, 0.05, 100);
        assert_eq!(few.position.len(), 100);
        assert!((few.area - 0.05).abs() < 1e-4);
    }

    /// The floor under a box standing on it, and the box's bottom, receive no light: their
    /// samples are left out; the box's other faces and the rest of the floor keep theirs.
    #[test]
    fn samples_under_and_inside_solids_are_left_out() {
        let quad = |a: Vec3, b: Vec3, c: Vec3, d: Vec3| [[a, b, c], [a, c, d]];
        let v = Vec3::new;
        // A 4 × 4 floor facing +y, and a unit cube on it (outward faces) at x, z in 1..2.
        let mut triangles: Vec<[Vec3; 3]> =
            quad(v(0., 0., 0.), v(0., 0., 4.), v(4., 0., 4.), v(4., 0., 0.)).to_vec();
        let (lo, hi) = (v(1., 0., 1.), v(2., 1., 2.));
        let corner = |x: bool, y: bool, z: bool| {
            v([lo.x, hi.x][x as usize], [lo.y, hi.y][y as usize], [lo.z, hi.z][z as usize])
        };
        let (f, t) = (false, true);
        for face in [
            quad(corner(f, f, f), corner(t, f, f), corner(t, f, t), corner(f, f, t)), // bottom, −y
            quad(corner(f, t, f), corner(f, t, t), corner(t, t, t), corner(t, t, f)), // top, +y
            quad(corner(f, f, f), corner(f, f, t), corner(f, t, t), corner(f, t, f)), // −x
            quad(corner(t, f, f), corner(t, t, f), corner(t, t, t), corner(t, f, t)), // +x
            quad(corner(f, f, f), corner(f, t, f), corner(t, t, f), corner(t, f, f)), // −z
            quad(corner(f, f, t), corner(t, f, t), corner(t, t, t), corner(f, t, t)), // +z
        ] {
            triangles.extend(face);
        }
        let albedo = vec![Vec3::splat(0.5); triangles.len()];
        let set = sample_surfaces(&triangles, &albedo, 0.05, MAX_SURFELS);
        let total = set.position.len() + set.buried;
        // 22 units² of surface, 2 of them buried (the floor under the box, the box's bottom).
        assert_eq!(total, 8800);
        assert!((780..=820).contains(&set.buried), "{} of {total} samples buried", set.buried);
        for (p, n) in set.position.iter().zip(&set.normal) {
            let under = p.y.abs() < 1e-6 && (1.0..=2.0).contains(&p.x) && (1.0..=2.0).contains(&p.z);
            assert!(!under, "a sample under the box was kept at {p}, normal {n}");
        }
        assert!(set.normal.iter().filter(|n| n.y < -0.99).count() == 0, "the box's bottom kept samples");
        // The floor but its covered unit, and the box's top: 16 units² at 400 samples a unit².
        let up = set.normal.iter().filter(|n| n.y > 0.99).count();
        assert!((6300..=6500).contains(&up), "{up} samples face up");
    }
}
