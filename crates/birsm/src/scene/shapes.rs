//! Tessellation of the scene file's analytic shapes into triangle meshes.
//!
//! Every triangle winds counter-clockwise seen from the side its normal faces; the unit tests
//! check that for every shape, since one-sided materials make a wrong winding a black surface.

use super::Mesh;
use glam::{Mat3, Vec3};

/// A planar quad from four corners, counter-clockwise seen from the visible side.
pub fn quad(name: String, c: [Vec3; 4], material: usize) -> Result<Mesh, String> {
    if c.iter().any(|p| !p.is_finite()) {
        return Err(format!("quad '{name}' has a non-finite corner"));
    }
    // Newell's method: robust normal of a (nearly) planar polygon.
    let mut n = Vec3::ZERO;
    for i in 0..4 {
        n += c[i].cross(c[(i + 1) % 4]);
    }
    let extent = (c[2] - c[0]).length().max((c[3] - c[1]).length());
    if n.length() <= 1e-9 * extent * extent || extent <= 0.0 {
        return Err(format!("quad '{name}' has zero area"));
    }
    let n = n.normalize();
    let off_plane = c.iter().map(|p| (*p - c[0]).dot(n).abs()).fold(0.0, f32::max);
    if off_plane > 0.02 * extent {
        return Err(format!("quad '{name}' is not planar (a corner is {off_plane} off its plane)"));
    }
    if off_plane <= 1e-5 * extent {
        return Ok(Mesh {
            name,
            positions: c.to_vec(),
            normals: vec![n; 4],
            uvs: vec![],
            indices: vec![0, 1, 2, 0, 2, 3],
            material,
        });
    }
    // Slightly bent (the published Cornell red wall is, by 1.6 mm): two flat triangles, each
    // with its own normal, so that shading normals match the geometry exactly.
    let tri_normal = |a: Vec3, b: Vec3, c: Vec3| (b - a).cross(c - a).normalize();
    let (n0, n1) = (tri_normal(c[0], c[1], c[2]), tri_normal(c[0], c[2], c[3]));
    Ok(Mesh {
        name,
        positions: vec![c[0], c[1], c[2], c[0], c[2], c[3]],
        normals: vec![n0, n0, n0, n1, n1, n1],
        uvs: vec![],
        indices: (0..6).collect(),
        material,
    })
}

/// A box of edge lengths `size` centred at `center`, rotated by `rotation_deg` (about x, then y,
/// then z). Faces point outwards, or inwards when `inward` is set.
pub fn cuboid(
    name: String,
    center: Vec3,
    size: Vec3,
    rotation_deg: Vec3,
    inward: bool,
    material: usize,
) -> Result<Mesh, String> {
    if !(center.is_finite() && size.is_finite() && rotation_deg.is_finite()) || size.min_element() <= 0.0 {
        return Err(format!("box '{name}' needs a finite centre and rotation and a positive size"));
    }
    let r = rotation_deg * (std::f32::consts::PI / 180.0);
    let rot = Mat3::from_rotation_z(r.z) * Mat3::from_rotation_y(r.y) * Mat3::from_rotation_x(r.x);
    let h = size * 0.5;
    let mut mesh = Mesh { name, positions: vec![], normals: vec![], uvs: vec![], indices: vec![], material };
    // Each face: outward normal axis and the two in-plane axes (u × v = n), so that corners
    // (−u−v, +u−v, +u+v, −u+v) run counter-clockwise seen from outside.
    for (n, u, v) in [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y, Vec3::X),
    ] {
        let base = mesh.positions.len() as u32;
        let normal = rot * if inward { -n } else { n };
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let local = (n + u * su + v * sv) * h;
            mesh.positions.push(center + rot * local);
            mesh.normals.push(normal);
        }
        let tri: [u32; 6] = if inward { [0, 2, 1, 0, 3, 2] } else { [0, 1, 2, 0, 2, 3] };
        mesh.indices.extend(tri.iter().map(|i| base + i));
    }
    Ok(mesh)
}

/// A UV sphere with `segments` slices around the equator and `segments / 2` rings; smooth normals.
pub fn sphere(
    name: String,
    center: Vec3,
    radius: f32,
    segments: u32,
    material: usize,
) -> Result<Mesh, String> {
    if !center.is_finite() || !radius.is_finite() || radius <= 0.0 {
        return Err(format!("sphere '{name}' needs a finite centre and a positive radius"));
    }
    if !(8..=512).contains(&segments) {
        return Err(format!("sphere '{name}' has {segments} segments, not in 8..=512"));
    }
    let rings = segments / 2;
    let mut mesh = Mesh { name, positions: vec![], normals: vec![], uvs: vec![], indices: vec![], material };
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            // The seam's last column repeats the first and the poles are exact, so that the
            // corners that meet there are equal (a closed surface, `scene::closed_triangles`;
            // sin(2π) and sin(π) in f32 are not 0).
            let phi = std::f32::consts::TAU * (s % segments) as f32 / segments as f32;
            let (sin_theta, cos_theta) = match r {
                0 => (0.0, 1.0),
                r if r == rings => (0.0, -1.0),
                _ => (theta.sin(), theta.cos()),
            };
            let n = Vec3::new(sin_theta * phi.cos(), cos_theta, sin_theta * phi.sin());
            mesh.positions.push(center + n * radius);
            mesh.normals.push(n);
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let (a, b) = (r * row + s, (r + 1) * row + s);
            // Skip the degenerate triangles at the poles.
            if r != 0 {
                mesh.indices.extend([a, a + 1, b]);
            }
            if r != rings - 1 {
                mesh.indices.extend([a + 1, b + 1, b]);
            }
        }
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mesh is one closed surface (BIRSM's opacity counts it once along each ray).
    fn assert_closed(mesh: &Mesh) {
        let triangles: Vec<[Vec3; 3]> =
            mesh.indices.chunks(3).map(|t| [0, 1, 2].map(|k| mesh.positions[t[k] as usize])).collect();
        let closed = super::super::closed_triangles(&triangles);
        assert!(closed.iter().all(|c| *c), "{}: not closed", mesh.name);
    }

    /// Every triangle's winding normal agrees with its vertex normals.
    fn assert_winding(mesh: &Mesh) {
        for t in mesh.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
            let geometric = (b - a).cross(c - a);
            assert!(geometric.length() > 0.0, "{}: degenerate triangle {t:?}", mesh.name);
            for k in t {
                assert!(
                    geometric.dot(mesh.normals[*k as usize]) > 0.0,
                    "{}: triangle {t:?} winds against its normal",
                    mesh.name
                );
            }
        }
    }

    #[test]
    fn quad_normal_follows_winding() {
        let m = quad("q".into(), [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y], 0).unwrap();
        assert!((m.normals[0] - Vec3::Z).length() < 1e-6);
        assert_winding(&m);
    }

    #[test]
    fn degenerate_and_nonplanar_quads_are_refused() {
        assert!(quad("q".into(), [Vec3::ZERO; 4], 0).is_err());
        let bent = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.5), Vec3::Y];
        assert!(quad("q".into(), bent, 0).unwrap_err().contains("not planar"));
        // Slightly bent: two triangles, each with its own exact normal.
        let slightly = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.01), Vec3::Y];
        let m = quad("q".into(), slightly, 0).unwrap();
        assert_eq!(m.positions.len(), 6);
        assert_winding(&m);
    }

    #[test]
    fn box_faces_point_out_or_in() {
        for inward in [false, true] {
            let m = cuboid(
                "b".into(),
                Vec3::new(1.0, 2.0, 3.0),
                Vec3::new(1.0, 2.0, 3.0),
                Vec3::new(10.0, 30.0, 5.0),
                inward,
                0,
            )
            .unwrap();
            assert_eq!(m.indices.len(), 36);
            assert_winding(&m);
            assert_closed(&m);
            for (p, n) in m.positions.iter().zip(&m.normals) {
                let outward = (*p - Vec3::new(1.0, 2.0, 3.0)).dot(*n) > 0.0;
                assert_eq!(outward, !inward);
            }
        }
    }

    #[test]
    fn sphere_is_closed_and_outward() {
        let m = sphere("s".into(), Vec3::ONE, 2.0, 16, 0).unwrap();
        assert_winding(&m);
        // Also about the origin, where f32's sin(π) and sin(2π) are not lost in the centre's
        // rounding: the seam and the poles meet exactly.
        assert_closed(&m);
        assert_closed(&sphere("s".into(), Vec3::ZERO, 0.5, 32, 0).unwrap());
        // Area converges to 4πr² from below.
        let area: f32 = m
            .indices
            .chunks(3)
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum();
        let exact = 4.0 * std::f32::consts::PI * 4.0;
        assert!(area < exact && area > 0.95 * exact, "area {area} vs {exact}");
        assert!(sphere("s".into(), Vec3::ONE, 2.0, 4, 0).is_err());
        assert!(sphere("s".into(), Vec3::ONE, -1.0, 16, 0).is_err());
    }
}
