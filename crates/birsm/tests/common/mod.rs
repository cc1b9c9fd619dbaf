//! Helpers shared by the GPU tests. A wgpu validation error panics in wgpu's default
//! uncaptured-error handler, which fails the test; nothing here installs an error scope.
#![allow(dead_code)]

use birsm::scene::{Camera, FovAxis, Light, Material, Mesh, Scene};
use birsm::{GpuContext, HdrImage, Offscreen, RenderSettings};
use glam::Vec3;

/// Opens the GPU, with wgpu's log (validation messages) going to the test output.
pub fn gpu() -> GpuContext {
    let _ = env_logger::builder().is_test(true).filter_level(log::LevelFilter::Warn).try_init();
    GpuContext::new().expect("a WebGPU-compliant adapter (run scripts/setup.sh)")
}

/// Renders `scene` at `size` and returns the offscreen renderer holding the frame.
pub fn render(gpu: &GpuContext, scene: Scene, settings: RenderSettings, size: (u32, u32)) -> Offscreen {
    let mut frame = Offscreen::new(gpu, scene, settings, size).expect("renderer");
    frame.render().expect("render");
    frame
}

/// A closed 2 × 2 × 2 box of inward faces of one `albedo`, centred on the origin, lit by a point
/// light of `intensity` W/sr at (0.2, 0.3, −0.1) inside it, seen from (0, 0, `eye_z`) with a
/// `fov`° view: all the light lands on its walls.
pub fn closed_box(albedo: Vec3, intensity: Vec3, eye_z: f32, fov: f32) -> Scene {
    let v = |v: Vec3| format!("[{}, {}, {}]", v.x, v.y, v.z);
    let text = format!(
        "name = \"closed-box\"\n[camera]\nposition = [0.0, 0.0, {eye_z}]\ntarget = [0.0, 0.0, 0.0]\nfov = {fov}\n\
         [[lights]]\ntype = \"point\"\nposition = [0.2, 0.3, -0.1]\nintensity = {}\n[materials.m]\nalbedo = {}\n\
         [[shapes]]\ntype = \"box\"\nmaterial = \"m\"\ncenter = [0.0, 0.0, 0.0]\nsize = [2.0, 2.0, 2.0]\ninward = true\n",
        v(intensity),
        v(albedo)
    );
    birsm::scene::SceneFile::parse(&text, std::path::Path::new("closed-box.toml"))
        .unwrap()
        .build(None)
        .unwrap()
}

/// A single-material scene of one quad, seen by `camera`, lit by `light`.
pub fn quad_scene(corners: [Vec3; 4], albedo: Vec3, camera: Camera, light: Light) -> Scene {
    let n = (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalize();
    Scene {
        name: "test-quad".into(),
        unit: "m".into(),
        materials: vec![Material::diffuse("m", albedo)],
        textures: vec![],
        meshes: vec![Mesh {
            name: "quad".into(),
            positions: corners.to_vec(),
            normals: vec![n; 4],
            uvs: vec![],
            indices: vec![0, 1, 2, 0, 2, 3],
            material: 0,
        }],
        lights: vec![light],
        camera,
        film: birsm::scene::Film { width: 64, height: 64 },
    }
}

/// A camera at `position` looking at `target` with a vertical-ish up.
pub fn camera(position: Vec3, target: Vec3, up: Vec3, fov_deg: f32) -> Camera {
    Camera { position, target, up, fov_deg, fov_axis: FovAxis::X }
}

/// Relative error |a − b| / |b|.
pub fn rel(a: f32, b: f32) -> f32 {
    (a - b).abs() / b.abs()
}

/// Pixels of `img` as (x, y, value).
pub fn pixels(img: &HdrImage) -> impl Iterator<Item = (u32, u32, [f32; 4])> + '_ {
    img.pixels.iter().enumerate().map(move |(i, p)| (i as u32 % img.width, i as u32 / img.width, *p))
}

/// Möller–Trumbore: whether the open segment from `a` to `b` hits a triangle of `meshes`.
pub fn segment_blocked<'a>(meshes: impl Iterator<Item = &'a Mesh>, a: Vec3, b: Vec3) -> bool {
    let d = b - a;
    for mesh in meshes {
        for t in mesh.indices.chunks(3) {
            let [p0, p1, p2] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
            let (e1, e2) = (p1 - p0, p2 - p0);
            let h = d.cross(e2);
            let det = e1.dot(h);
            if det.abs() < 1e-12 {
                continue;
            }
            let s = a - p0;
            let u = s.dot(h) / det;
            if !(0.0..=1.0).contains(&u) {
                continue;
            }
            let q = s.cross(e1);
            let v = d.dot(q) / det;
            if v < 0.0 || u + v > 1.0 {
                continue;
            }
            let t = e2.dot(q) / det;
            if t > 1e-4 && t < 1.0 - 1e-4 {
                return true;
            }
        }
    }
    false
}
