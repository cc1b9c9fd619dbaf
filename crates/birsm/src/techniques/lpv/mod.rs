//! Light Propagation Volumes (Kaplanyan & Dachsbacher, "Cascaded Light Propagation Volumes for
//! Real-Time Indirect Illumination", I3D 2010; docs/lpv.md): BIRSM's strongest peer, fed by the same
//! reflective shadow map.
//!
//! 1. **Grid.** A cube of `resolution`³ cells around the scene box ([`LpvGrid`]). Each cell holds
//!    the radiant intensity I(ω) of the light in it as 2-band spherical harmonics, 4 coefficients
//!    per colour channel ([`sh`]).
//! 2. **Injection** (paper §3.1). Every lit RSM texel is a VPL of flux Φ and normal n: a Lambertian
//!    emitter I(ω) = Φ/π · max(0, n·ω), projected into SH as Φ/π · (√π/2, √(π/3)·n), added to the
//!    cell that contains its position moved half a cell along n (the paper's offset against
//!    self-lighting and wrong-side injection). Integer atomics in fixed point, as BIRSM's.
//! 3. **Geometry volume** (paper §3.2, optional: `occlusion`). A second grid, offset by half a cell
//!    (its cell centres are the light grid's cell corners), holds the blocking probability
//!    B(ω) = A/s² · max(0, −n·ω) of the surfels that fall in it, projected into SH, from the RSM
//!    texels and from the camera's G-buffer (each surfel of area A, s the cell size; the grid
//!    keeps, per cell, whichever of the two views saw more).
//! 4. **Propagation** (paper §3.3). Each iteration, every cell gathers from its 6 neighbours: for
//!    the 5 faces of the cell that the neighbour sees, the flux through the face is
//!    Δω_f · I_s(ω_f) (ω_f from the neighbour's centre to the face centre; Δω = 0.4006696846 sr
//!    for the face straight ahead, 0.4234413544 sr for the 4 side faces), times the
//!    transmittance 1 − B(d) of the geometry volume at the face between them (not in the first
//!    iteration, as in the paper), and is re-emitted from the cell's centre as a clamped-cosine
//!    lobe along the face's normal, Φ_f/π · (√π/2, √(π/3)·n_f). The faces see the sphere in
//!    6 · (Δω_front + 4 Δω_side) = 4π · 1.0001 sr, so an isotropic cell passes on all its flux. All
//!    iterations, including the injected one, are accumulated.
//! 5. **Gather.** Per camera pixel at x with normal n the accumulated grid is read trilinearly
//!    (hardware filtering) half a cell in front of the surface; irradiance
//!    E = (1/s²) ∫ I(ω) max(0, −n·ω) dω = ((√π/2)·c₀ − √(π/3)·c₁·n)/s², radiance albedo/π · E.
//!    **Damping** (paper §5, self-illumination): the paper dampens where the intensity's
//!    derivative along the normal says the light flows out of the surface. Here: the DC
//!    intensity one cell further out is compared with the one half a cell out; where it falls
//!    (the surface is lit by its own VPLs), E is scaled by their ratio.
//!
//! The CPU golden model of injection, one propagation step and the gather is
//! [`reference`](mod@reference); the GPU is tested against it.

pub mod gpu;
pub mod reference;

use crate::error::{Error, Result};
use crate::scene::Aabb;
use glam::Vec3;
use serde::{Deserialize, Serialize};

pub use crate::techniques::birsm::VolumeFilter;

/// Settings of the `lpv` technique.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LpvSettings {
    /// Cells per side of the cubic grid around the scene. Default 32 (the paper's); range
    /// 8..=128.
    pub resolution: u32,
    /// Propagation iterations: how many cells light travels. Default 8 (the paper's); range
    /// 0..=128 (0: the injected light only).
    pub iterations: u32,
    /// Fuzzy occlusion of the propagation by the geometry volume. Default false (the paper makes
    /// it optional).
    pub occlusion: bool,
    /// Dampen self-illumination by the intensity gradient along the normal. Default true.
    pub damping: bool,
    /// Scale of the indirect light, 1 = physical. Default 1; range 0..=100.
    pub intensity: f32,
    /// Reconstruction of the grid in the gather. Default [`VolumeFilter::Trilinear`] (the
    /// paper's); [`VolumeFilter::Cubic`] removes its bands at 8× the texture reads.
    pub filter: VolumeFilter,
}

impl Default for LpvSettings {
    fn default() -> Self {
        Self {
            resolution: 32,
            iterations: 8,
            occlusion: false,
            damping: true,
            intensity: 1.0,
            filter: VolumeFilter::Trilinear,
        }
    }
}

impl LpvSettings {
    /// The settings the grid depends on: all but the gather's [`VolumeFilter`], so that
    /// switching the filter keeps the grid (and the static-light cache).
    pub fn light_part(&self) -> LpvSettings {
        LpvSettings { filter: VolumeFilter::default(), ..self.clone() }
    }

    /// Checks the ranges and the device's 3D-texture limit.
    pub fn validate(&self, limits: &wgpu::Limits) -> Result<()> {
        use crate::ranges::*;
        let bad = |m: String| Err(Error::InvalidSettings(m));
        if !LPV_RESOLUTION.contains(&self.resolution) {
            return bad(format!("LPV resolution {} is not in {}", self.resolution, text(&LPV_RESOLUTION)));
        }
        if 3 * self.resolution > limits.max_texture_dimension_3d {
            return bad(format!(
                "LPV resolution {} needs 3D textures {} wide, more than this device's max_texture_dimension_3d ({})",
                self.resolution,
                3 * self.resolution,
                limits.max_texture_dimension_3d
            ));
        }
        if !LPV_ITERATIONS.contains(&self.iterations) {
            return bad(format!("LPV iterations {} is not in {}", self.iterations, text(&LPV_ITERATIONS)));
        }
        if !(self.intensity.is_finite() && INTENSITY.contains(&self.intensity)) {
            return bad(format!("LPV intensity {} is not in {}", self.intensity, text(&INTENSITY)));
        }
        Ok(())
    }
}

/// The light grid: `n`³ cubic cells of side `cell` from `min`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LpvGrid {
    /// Corner of cell (0, 0, 0).
    pub min: Vec3,
    /// Cell side, scene units.
    pub cell: f32,
    /// Cells per side.
    pub n: u32,
}

/// Padding around the scene box, as a fraction of its largest side (room for the half-cell
/// injection offset of surfaces on the box's faces).
const GRID_PADDING: f32 = 0.02;

impl LpvGrid {
    /// The cube around `bounds` (centred on it, side = its largest side plus padding).
    pub fn new(bounds: &Aabb, n: u32) -> Self {
        let side = bounds.size().max_element() * (1.0 + 2.0 * GRID_PADDING);
        Self { min: bounds.center() - Vec3::splat(0.5 * side), cell: side / n as f32, n }
    }

    /// Continuous cell coordinates of a world point (cell i spans [i, i + 1)).
    pub fn to_grid(&self, p: Vec3) -> Vec3 {
        (p - self.min) / self.cell
    }

    /// The cell containing `p`, if inside the grid.
    pub fn cell_of(&self, p: Vec3) -> Option<[u32; 3]> {
        let g = self.to_grid(p).floor();
        let n = self.n as f32;
        (g.cmpge(Vec3::ZERO).all() && g.cmplt(Vec3::splat(n)).all())
            .then_some([g.x as u32, g.y as u32, g.z as u32])
    }

    /// Linear index of a cell.
    pub fn index(&self, c: [u32; 3]) -> usize {
        ((c[2] * self.n + c[1]) * self.n + c[0]) as usize
    }

    /// Cells in all.
    pub fn cells(&self) -> usize {
        (self.n * self.n * self.n) as usize
    }
}

/// 2-band real spherical harmonics: coefficients `[c₀, c_x, c_y, c_z]` of the basis
/// `[Y₀, Y₁·x, Y₁·y, Y₁·z]`.
pub mod sh {
    use glam::{Vec3, Vec4};

    /// Y₀₀ = 1/(2√π).
    pub const Y0: f32 = 0.282_094_8;
    /// Y₁ = √3/(2√π).
    pub const Y1: f32 = 0.488_602_5;
    /// SH of the clamped cosine max(0, n·ω): DC √π/2.
    pub const LOBE0: f32 = 0.886_226_9;
    /// SH of the clamped cosine: linear √(π/3).
    pub const LOBE1: f32 = 1.023_326_7;
    /// Solid angle of the face straight ahead, seen from the neighbour's centre (sr).
    pub const FRONT_FACE: f32 = 0.400_669_7;
    /// Solid angle of a side face, seen from the neighbour's centre (sr).
    pub const SIDE_FACE: f32 = 0.423_441_35;

    /// The basis evaluated in direction `w` (unit).
    pub fn basis(w: Vec3) -> Vec4 {
        Vec4::new(Y0, Y1 * w.x, Y1 * w.y, Y1 * w.z)
    }

    /// The clamped cosine lobe around `n` (unit).
    pub fn lobe(n: Vec3) -> Vec4 {
        Vec4::new(LOBE0, LOBE1 * n.x, LOBE1 * n.y, LOBE1 * n.z)
    }

    /// Value of `c` in direction `w`.
    pub fn eval(c: Vec4, w: Vec3) -> f32 {
        c.dot(basis(w))
    }

    /// ∫ f(ω) dω of the function with coefficients `c` (only the DC term integrates).
    pub fn integral(c: Vec4) -> f32 {
        c.x * Y0 * 4.0 * std::f32::consts::PI
    }
}

/// The 6 propagation directions ±x, ±y, ±z.
pub const DIRECTIONS: [[i32; 3]; 6] = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]];
