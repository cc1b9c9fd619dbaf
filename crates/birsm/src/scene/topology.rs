//! Which triangles bound a solid: BIRSM's opacity volume (`techniques/birsm/opacity.rs`) lets a
//! closed surface block a family's light once, where the light enters it, and an open one (a
//! wall, a quad) block it on both of its sides.

use glam::Vec3;

/// Whether each of `triangles` belongs to a closed surface: a set of triangles, connected by
/// shared edges, in which every edge is run as often in one direction as in the other
/// (consistently wound and watertight, the boundary of a solid: a box, a sphere, a closed mesh,
/// also boxes that touch along an edge, which each run it once each way). Corners are the same
/// vertex where their coordinates are equal. Degenerate triangles (two equal corners) are
/// skipped and count as open. A surface with a border (a quad, `cornell`'s blocks, which are
/// open at the bottom) is open.
pub fn closed_triangles(triangles: &[[Vec3; 3]]) -> Vec<bool> {
    use std::collections::HashMap;
    let key = |p: Vec3| p.to_array().map(|x| if x == 0.0 { 0 } else { x.to_bits() });
    let mut ids: HashMap<[u32; 3], usize> = HashMap::new();
    let corners: Vec<[usize; 3]> = triangles
        .iter()
        .map(|t| {
            t.map(|p| {
                let next = ids.len();
                *ids.entry(key(p)).or_insert(next)
            })
        })
        .collect();
    let degenerate = |c: &[usize; 3]| c[0] == c[1] || c[1] == c[2] || c[2] == c[0];
    // Per undirected edge: its uses from the lower id to the higher and back, and a triangle.
    let mut edges: HashMap<(usize, usize), (u32, u32, usize)> = HashMap::new();
    for (t, c) in corners.iter().enumerate().filter(|(_, c)| !degenerate(c)) {
        for e in 0..3 {
            let (a, b) = (c[e], c[(e + 1) % 3]);
            let entry = edges.entry((a.min(b), a.max(b))).or_insert((0, 0, t));
            if a < b {
                entry.0 += 1;
            } else {
                entry.1 += 1;
            }
        }
    }
    // Union-find of the triangles that share an edge.
    let mut parent: Vec<usize> = (0..triangles.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (t, c) in corners.iter().enumerate().filter(|(_, c)| !degenerate(c)) {
        for e in 0..3 {
            let (a, b) = (c[e], c[(e + 1) % 3]);
            let other = edges[&(a.min(b), a.max(b))].2;
            let (x, y) = (root(&mut parent, t), root(&mut parent, other));
            parent[x] = y;
        }
    }
    let mut open = vec![false; triangles.len()];
    for (t, c) in corners.iter().enumerate() {
        if degenerate(c) {
            continue;
        }
        let leaky = (0..3).any(|e| {
            let (a, b) = (c[e], c[(e + 1) % 3]);
            let (forward, backward, _) = edges[&(a.min(b), a.max(b))];
            forward != backward
        });
        if leaky {
            let r = root(&mut parent, t);
            open[r] = true;
        }
    }
    corners.iter().enumerate().map(|(t, c)| !degenerate(c) && !open[root(&mut parent, t)]).collect()
}
