//! Export to Mitsuba 3: a scene XML (loadable by `mitsuba.load_file`) with one binary PLY per
//! mesh beside it, so that Mitsuba renders the same triangles, albedos, light and camera.
//!
//! Conventions matched (Mitsuba 3 documentation of `perspective`, `spot`, `directional`,
//! `diffuse`, `hdrfilm`): the camera is `perspective` with the same `fov` and `fov_axis` and a
//! `lookat` transform; the film uses a `box` reconstruction filter so a pixel is the average
//! over its own area; the spot is Mitsuba's `spot` with `cutoff_angle`/`beam_width` in degrees
//! and `intensity` in W/sr; the sun is `directional` with `irradiance` and `direction` (where
//! the light travels). Lengths are written in the scene's own unit, so intensities keep their
//! meaning. The integrator is `path` with a `max_depth` given by the caller (2: direct only,
//! 3: one bounce), and the sampler `multijitter`.

use crate::error::{Error, Result};
use crate::scene::{FovAxis, Light, Mesh, Scene};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What to write besides the scene itself.
#[derive(Debug, Clone, PartialEq)]
pub struct MitsubaExport {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Samples per pixel of the `multijitter` sampler (overridable with `spp` at render time).
    pub spp: u32,
    /// Path-integrator depth: 2 renders direct light only, 3 direct plus one bounce.
    pub max_depth: u32,
}

fn v3(v: glam::Vec3) -> String {
    format!("{:e}, {:e}, {:e}", v.x, v.y, v.z)
}

fn io_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::WriteImage { path: path.to_path_buf(), message: e.to_string() }
}

/// Writes `dir/scene.xml` and `dir/meshes/*.ply`; returns the XML's path.
pub fn export(scene: &Scene, options: &MitsubaExport, dir: &Path) -> Result<PathBuf> {
    scene.validate()?;
    if let Some(m) = scene.materials.iter().find(|m| m.texture.is_some() || m.alpha_cutoff.is_some()) {
        return Err(crate::Error::InvalidSettings(format!(
            "material '{}' is textured or alpha-masked, which the Mitsuba export does not write yet \
             (untextured scenes only)",
            m.name
        )));
    }
    let meshes = dir.join("meshes");
    std::fs::create_dir_all(&meshes).map_err(|e| io_error(&meshes, e))?;
    let mut xml = String::new();
    let _ = writeln!(xml, "<?xml version=\"1.0\" encoding=\"utf-8\"?>");
    let _ = writeln!(
        xml,
        "<!-- Exported by birsm from scene '{}' (unit: {}). Render with tools/reference. -->",
        scene.name, scene.unit
    );
    let _ = writeln!(xml, "<scene version=\"3.0.0\">");
    let _ = writeln!(xml, "    <default name=\"spp\" value=\"{}\"/>", options.spp);
    let _ = writeln!(xml, "    <default name=\"max_depth\" value=\"{}\"/>", options.max_depth);
    let _ = writeln!(xml, "    <default name=\"seed\" value=\"0\"/>");
    let _ = writeln!(
        xml,
        "    <integrator type=\"path\">\n        <integer name=\"max_depth\" value=\"$max_depth\"/>\n    </integrator>"
    );
    let c = &scene.camera;
    let axis = match c.fov_axis {
        FovAxis::X => "x",
        FovAxis::Y => "y",
    };
    let _ = writeln!(
        xml,
        r#"    <sensor type="perspective">
        <string name="fov_axis" value="{axis}"/>
        <float name="fov" value="{fov:e}"/>
        <float name="near_clip" value="{near:e}"/>
        <float name="far_clip" value="{far:e}"/>
        <transform name="to_world">
            <lookat origin="{origin}" target="{target}" up="{up}"/>
        </transform>
        <sampler type="multijitter">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="{w}"/>
            <integer name="height" value="{h}"/>
            <string name="pixel_format" value="rgb"/>
            <rfilter type="box"/>
        </film>
    </sensor>"#,
        fov = c.fov_deg,
        near = c.depth_range(&scene.bounds()).0 * 0.5,
        far = c.depth_range(&scene.bounds()).1 * 2.0,
        origin = v3(c.position),
        target = v3(c.target),
        up = v3(c.up),
        w = options.width,
        h = options.height,
    );
    for (i, m) in scene.materials.iter().enumerate() {
        let _ = writeln!(
            xml,
            "    <bsdf type=\"diffuse\" id=\"mat{i}\">\n        <!-- {} -->\n        <rgb name=\"reflectance\" value=\"{}\"/>\n    </bsdf>",
            m.name,
            v3(m.albedo)
        );
    }
    for (i, mesh) in scene.meshes.iter().enumerate() {
        let file = format!("{i:03}.ply");
        write_ply(mesh, &meshes.join(&file))?;
        let _ = writeln!(
            xml,
            "    <shape type=\"ply\">\n        <!-- {} -->\n        <string name=\"filename\" value=\"meshes/{file}\"/>\n        <ref id=\"mat{}\"/>\n    </shape>",
            mesh.name, mesh.material
        );
    }
    for light in &scene.lights {
        write_emitter(&mut xml, light);
    }
    let _ = writeln!(xml, "</scene>");
    let path = dir.join("scene.xml");
    std::fs::write(&path, xml).map_err(|e| io_error(&path, e))?;
    Ok(path)
}

/// One `<emitter>`: Mitsuba 3's `directional`, `spot` or `point`.
fn write_emitter(xml: &mut String, light: &Light) {
    match light {
        Light::Directional(d) => {
            let _ = writeln!(
                xml,
                "    <emitter type=\"directional\">\n        <vector name=\"direction\" value=\"{}\"/>\n        <rgb name=\"irradiance\" value=\"{}\"/>\n    </emitter>",
                v3(d.direction),
                v3(d.irradiance)
            );
        }
        Light::Spot(s) => {
            // Mitsuba's spot points along +z of its frame; `lookat` needs an up not parallel to it.
            let up = if s.direction.y.abs() > 0.99 { glam::Vec3::Z } else { glam::Vec3::Y };
            let _ = writeln!(
                xml,
                r#"    <emitter type="spot">
        <transform name="to_world">
            <lookat origin="{}" target="{}" up="{}"/>
        </transform>
        <rgb name="intensity" value="{}"/>
        <float name="cutoff_angle" value="{:e}"/>
        <float name="beam_width" value="{:e}"/>
    </emitter>"#,
                v3(s.position),
                v3(s.position + s.direction),
                v3(up),
                v3(s.intensity),
                s.cutoff_deg,
                s.beam_width_deg
            );
        }
        Light::Point(p) => {
            let _ = writeln!(
                xml,
                "    <emitter type=\"point\">\n        <point name=\"position\" value=\"{}\"/>\n        <rgb name=\"intensity\" value=\"{}\"/>\n    </emitter>",
                v3(p.position),
                v3(p.intensity)
            );
        }
    }
}

/// A binary little-endian PLY with positions, normals and triangles.
fn write_ply(mesh: &Mesh, path: &Path) -> Result<()> {
    let mut bytes = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\n\
         property float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face {}\n\
         property list uchar int vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.indices.len() / 3
    )
    .into_bytes();
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        for v in [p.x, p.y, p.z, n.x, n.y, n.z] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    for t in mesh.indices.chunks(3) {
        bytes.push(3);
        for i in t {
            bytes.extend_from_slice(&(*i as i32).to_le_bytes());
        }
    }
    std::fs::write(path, bytes).map_err(|e| io_error(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reads back a PLY written by [`write_ply`].
    fn read_ply(path: &Path) -> (Vec<[f32; 6]>, Vec<[i32; 3]>) {
        let bytes = std::fs::read(path).unwrap();
        let end = bytes.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        let header = std::str::from_utf8(&bytes[..end]).unwrap();
        let count = |what: &str| -> usize {
            header.lines().find_map(|l| l.strip_prefix(what)).unwrap().trim().parse().unwrap()
        };
        let (nv, nf) = (count("element vertex "), count("element face "));
        let f32s = |at: usize| f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        let verts = (0..nv).map(|i| std::array::from_fn(|k| f32s(end + i * 24 + k * 4))).collect();
        let faces_at = end + nv * 24;
        let faces = (0..nf)
            .map(|i| {
                let at = faces_at + i * 13;
                assert_eq!(bytes[at], 3);
                std::array::from_fn(|k| {
                    i32::from_le_bytes(bytes[at + 1 + k * 4..at + 5 + k * 4].try_into().unwrap())
                })
            })
            .collect();
        assert_eq!(bytes.len(), faces_at + nf * 13);
        (verts, faces)
    }

    /// Every light is written; a point light as Mitsuba's `point` (and Mitsuba renders it as
    /// birsm does: `cornell-lamp`'s direct image is within 0.3 % of the reference's,
    /// docs/quality.md).
    #[test]
    fn export_writes_every_light() {
        let scene = Scene::builtin("cornell-lamp").unwrap();
        let dir = std::env::temp_dir().join(format!("birsm-export-lamp-{}", std::process::id()));
        let options = MitsubaExport { width: 16, height: 16, spp: 4, max_depth: 2 };
        let xml = std::fs::read_to_string(export(&scene, &options, &dir).unwrap()).unwrap();
        assert_eq!(xml.matches("<emitter ").count(), 2);
        let point = "<emitter type=\"point\">\n        <point name=\"position\" value=\"1.7e2, 3.3e2, 2e1\"/>\n        <rgb name=\"intensity\" value=\"1.2e5, 9.6e4, 6.6e4\"/>";
        assert!(xml.contains(r#"<emitter type="spot">"#) && xml.contains(point), "{xml}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn export_writes_the_same_triangles_light_and_camera() {
        let scene = Scene::builtin("cornell").unwrap();
        let dir = std::env::temp_dir().join(format!("birsm-export-{}", std::process::id()));
        let options = MitsubaExport { width: 64, height: 48, spp: 16, max_depth: 2 };
        let xml = std::fs::read_to_string(export(&scene, &options, &dir).unwrap()).unwrap();
        for needle in [
            r#"<emitter type="spot">"#,
            r#"<float name="cutoff_angle" value="4.5e1"/>"#,
            r#"<float name="beam_width" value="3.5e1"/>"#,
            r#"<string name="fov_axis" value="x"/>"#,
            r#"<float name="fov" value="3.93077e1"/>"#,
            r#"<rfilter type="box"/>"#,
            r#"<integer name="width" value="64"/>"#,
            r#"<lookat origin="2.78e2, 2.73e2, -8e2""#,
            r#"<default name="max_depth" value="2"/>"#,
        ] {
            assert!(xml.contains(needle), "missing {needle}");
        }
        assert_eq!(xml.matches("<shape type=\"ply\">").count(), scene.meshes.len());
        for (i, mesh) in scene.meshes.iter().enumerate() {
            let (verts, faces) = read_ply(&dir.join(format!("meshes/{i:03}.ply")));
            assert_eq!(verts.len(), mesh.positions.len());
            for (v, (p, n)) in verts.iter().zip(mesh.positions.iter().zip(&mesh.normals)) {
                assert_eq!(v, &[p.x, p.y, p.z, n.x, n.y, n.z]);
            }
            let flat: Vec<u32> = faces.iter().flatten().map(|i| *i as u32).collect();
            assert_eq!(flat, mesh.indices);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
