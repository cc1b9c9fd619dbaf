//! The closed room of the exact probes (`probes`, `perpendicular_probe`): [LO, HI]³ in the
//! unit box, its six walls as triangles for the opacity volume.

use birsm::techniques::birsm::plane_axes;
use birsm::techniques::birsm::reference::Vpl;
use glam::Vec3;
use std::f32::consts::PI;

/// The room's walls lie at these coordinates of the unit box.
pub const LO: f32 = 0.05;
pub const HI: f32 = 0.95;

/// The point at `at` along axis `a` and (x, y) along its plane axes (`plane_axes`).
pub fn point(a: usize, at: f32, x: f32, y: f32) -> Vec3 {
    let (u, v) = plane_axes(a);
    let mut q = Vec3::ZERO;
    q[a] = at;
    q[u] = x;
    q[v] = y;
    q
}

/// The six walls, two triangles each.
pub fn walls() -> Vec<[Vec3; 3]> {
    let mut walls = Vec::new();
    for a in 0..3 {
        for at in [LO, HI] {
            let p = |x, y| point(a, at, x, y);
            walls.push([p(LO, LO), p(HI, LO), p(HI, HI)]);
            walls.push([p(LO, LO), p(HI, HI), p(LO, HI)]);
        }
    }
    walls
}

/// The exact unoccluded irradiance of `vpls` at x (normal `normal`): Σ Φ cos θ_e cos θ_r / (π r²),
/// the red channel.
pub fn exact(vpls: &[Vpl], x: Vec3, normal: Vec3) -> f32 {
    vpls.iter()
        .map(|e| {
            let d = x - e.position;
            let r2 = d.length_squared();
            let r = d / r2.sqrt();
            e.flux.x * e.normal.dot(r).max(0.0) * (-normal.dot(r)).max(0.0) / (PI * r2)
        })
        .sum()
}
