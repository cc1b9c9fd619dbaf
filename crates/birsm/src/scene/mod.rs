//! The scene model: triangle meshes with per-vertex normals, diffuse materials, up to
//! [`MAX_LIGHTS`] lights and a perspective camera.
//!
//! # Units and conventions
//! - **Length** is in the scene's own unit ([`Scene::unit`]: `mm` for `cornell`, `m` for `room`).
//!   Light quantities are per that unit: a spot's intensity is in W/sr and gives irradiance
//!   `I·cosθ/d²` with `d` in scene units; a directional light's irradiance is in W per unit².
//!   Radiance in the output image is in W/(sr·unit²). Exporters must keep the unit.
//! - **Colour** is linear RGB. Albedos are diffuse reflectances in `[0, 1)`.
//! - **World space** is right-handed, y up (the Cornell box data's frame).
//! - **Normals** face the visible side. Surfaces are one-sided as in Mitsuba 3's `diffuse`: seen
//!   from behind they are black, and they reflect no light that arrives from behind. Triangles
//!   wind counter-clockwise seen from the side their normal faces.
//! - **Camera**: Mitsuba 3's `perspective` sensor. `fov` in degrees on `fov_axis` (`x`, the
//!   default, is horizontal); the view is `look_at(position, target, up)`; image right is
//!   `normalize(forward × up)`, row 0 is the top row, pixel `(i, j)` has its centre at
//!   `((i + 0.5)/W, (j + 0.5)/H)`.
//! - **Lights** follow Mitsuba 3's `directional`, `spot` and `point` emitters, see [`Light`].

pub mod file;
pub mod model;
mod shapes;
mod topology;

pub use file::{SceneFile, ShapeDesc};
pub use topology::closed_triangles;

use crate::error::SceneError;
use glam::{Mat4, Vec2, Vec3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A diffuse (Lambertian) material.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name used by shapes in scene files.
    pub name: String,
    /// Diffuse reflectance, linear RGB, each channel in `[0, 1)`; multiplies the texture.
    pub albedo: Vec3,
    /// Base-colour texture, an index into [`Scene::textures`], read with the mesh's UVs.
    pub texture: Option<usize>,
    /// Alpha-mask cut-out: texels whose alpha (texture alpha × `alpha`) is below this are not
    /// surface at all — in the G-buffer, the RSM and the shadow map (glTF `alphaMode: MASK`).
    pub alpha_cutoff: Option<f32>,
    /// Opacity factor for the cut-out test (glTF's base-colour alpha), default 1.
    pub alpha: f32,
}

impl Material {
    /// An untextured, opaque diffuse material.
    pub fn diffuse(name: impl Into<String>, albedo: Vec3) -> Self {
        Material { name: name.into(), albedo, texture: None, alpha_cutoff: None, alpha: 1.0 }
    }
}

/// An 8-bit RGBA texture whose RGB is sRGB-encoded (as glTF and image files store colour).
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    /// Name (the file or the glTF image name), for messages.
    pub name: String,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// `width × height × 4` bytes, row 0 at the top (UV v = 0).
    pub rgba: Vec<u8>,
}

impl Texture {
    /// The mean colour of its texels, linear (decoded from sRGB); white when it has none.
    pub fn mean_linear(&self) -> Vec3 {
        let decode = |c: u8| {
            let c = c as f32 / 255.0;
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        };
        let table: Vec<f32> = (0..=255u8).map(decode).collect();
        let count = self.rgba.len() / 4;
        if count == 0 {
            return Vec3::ONE;
        }
        let sum = self.rgba.chunks_exact(4).fold(glam::DVec3::ZERO, |s, t| {
            s + glam::DVec3::new(
                table[t[0] as usize] as f64,
                table[t[1] as usize] as f64,
                table[t[2] as usize] as f64,
            )
        });
        (sum / count as f64).as_vec3()
    }
}

/// An indexed triangle mesh with one material.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Name, for labels and error messages.
    pub name: String,
    /// Vertex positions in world space.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals in world space, one per position.
    pub normals: Vec<Vec3>,
    /// Texture coordinates, one per position, or empty when the mesh has none.
    pub uvs: Vec<Vec2>,
    /// Triangle list, counter-clockwise seen from the side the normals face.
    pub indices: Vec<u32>,
    /// Index into [`Scene::materials`].
    pub material: usize,
}

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// Centre of the box.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    /// Edge lengths.
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }
    /// The eight corners.
    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }
}

/// A directional light (Mitsuba 3 `directional`): parallel rays, like the sun.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionalLight {
    /// Unit direction the light *travels* in (from the light towards the scene).
    pub direction: Vec3,
    /// Irradiance on a surface perpendicular to the beam, linear RGB, W per unit².
    pub irradiance: Vec3,
}

/// A spot light (Mitsuba 3 `spot`): a point light limited to a cone.
///
/// The angular profile is Mitsuba's: full intensity within `beam_width` of the axis, then
/// falling **linearly in angle** to zero at `cutoff` ([`SpotLight::falloff`]). A surface point at
/// distance `d` whose normal makes angle `θ` with the direction to the light receives the
/// irradiance `E = I · falloff · cosθ / d²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpotLight {
    /// Position in world space.
    pub position: Vec3,
    /// Unit direction of the cone's axis.
    pub direction: Vec3,
    /// Radiant intensity on the axis, linear RGB, W/sr.
    pub intensity: Vec3,
    /// Half-angle of the cone in degrees, `(0, 85]`; no light beyond it.
    pub cutoff_deg: f32,
    /// Half-angle of the fully lit inner cone in degrees, `(0, cutoff_deg]`.
    pub beam_width_deg: f32,
}

impl SpotLight {
    /// Mitsuba 3's spot falloff for a direction at angle `acos(cos_theta)` from the axis.
    pub fn falloff(&self, cos_theta: f32) -> f32 {
        let cutoff = self.cutoff_deg.to_radians();
        let beam = self.beam_width_deg.to_radians();
        if cos_theta <= cutoff.cos() {
            0.0
        } else if cos_theta >= beam.cos() || cutoff <= beam {
            1.0
        } else {
            ((cutoff - cos_theta.clamp(-1.0, 1.0).acos()) / (cutoff - beam)).clamp(0.0, 1.0)
        }
    }

    /// Irradiance (linear RGB) at point `x` with unit normal `n`, ignoring shadows.
    pub fn irradiance_at(&self, x: Vec3, n: Vec3) -> Vec3 {
        let to_light = self.position - x;
        let d2 = to_light.length_squared();
        let l = to_light / d2.sqrt();
        let cos_receiver = n.dot(l).max(0.0);
        let cos_axis = self.direction.dot(-l);
        self.intensity * self.falloff(cos_axis) * cos_receiver / d2
    }
}

/// A point light (Mitsuba 3 `point`): the same intensity in every direction. A surface point at
/// distance `d` whose normal makes angle `θ` with the direction to the light receives
/// `E = I · cosθ / d²`; the light emits `4π · I` in all.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLight {
    /// Position in world space.
    pub position: Vec3,
    /// Radiant intensity, linear RGB, W/sr.
    pub intensity: Vec3,
}

impl PointLight {
    /// Irradiance (linear RGB) at point `x` with unit normal `n`, ignoring shadows.
    pub fn irradiance_at(&self, x: Vec3, n: Vec3) -> Vec3 {
        let to_light = self.position - x;
        let d2 = to_light.length_squared();
        self.intensity * n.dot(to_light / d2.sqrt()).max(0.0) / d2
    }
}

/// One of the scene's light sources (a scene has 1..=[`MAX_LIGHTS`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// Sun-like parallel light.
    Directional(DirectionalLight),
    /// Cone-limited point light.
    Spot(SpotLight),
    /// Omnidirectional point light (a ceiling lamp).
    Point(PointLight),
}

/// The most lights a scene may have. Each light has its own shadow map and RSM (a point light
/// six, one per cube face: docs/scene-format.md), so memory and the light's-view passes grow
/// with the count; the light volumes of BIRSM and LPV do not.
pub const MAX_LIGHTS: usize = 8;

impl Light {
    /// The light moved by the affine transform `m` (positions transformed, directions rotated).
    pub fn transformed(self, m: &Mat4) -> Self {
        match self {
            Light::Directional(mut d) => {
                d.direction = m.transform_vector3(d.direction).normalize();
                Light::Directional(d)
            }
            Light::Spot(mut s) => {
                s.position = m.transform_point3(s.position);
                s.direction = m.transform_vector3(s.direction).normalize();
                Light::Spot(s)
            }
            Light::Point(mut p) => {
                p.position = m.transform_point3(p.position);
                Light::Point(p)
            }
        }
    }

    /// The light turned by `degrees` about the vertical (y): a sun's travel direction or a
    /// spot's axis; a point light's position about the vertical axis a tenth of the scene's
    /// diagonal beside the centre of `bounds` (so a lamp on the centre line moves too). What
    /// `birsm bench` and the soak test do to move a light.
    pub fn turned(self, degrees: f32, bounds: &Aabb) -> Self {
        let q = glam::Quat::from_rotation_y(degrees.to_radians());
        match self {
            Light::Directional(mut d) => {
                d.direction = q * d.direction;
                Light::Directional(d)
            }
            Light::Spot(mut s) => {
                s.direction = q * s.direction;
                Light::Spot(s)
            }
            Light::Point(mut p) => {
                let pivot = bounds.center() + Vec3::X * (0.1 * bounds.size().length());
                p.position = pivot + q * (p.position - pivot);
                Light::Point(p)
            }
        }
    }

    /// Irradiance (linear RGB) at point `x` with unit normal `n`, ignoring shadows.
    pub fn irradiance_at(&self, x: Vec3, n: Vec3) -> Vec3 {
        match self {
            Light::Directional(d) => d.irradiance * n.dot(-d.direction).max(0.0),
            Light::Spot(s) => s.irradiance_at(x, n),
            Light::Point(p) => p.irradiance_at(x, n),
        }
    }

    /// Whether the light's parameters are usable (finite, unit directions, non-negative
    /// colour, cone angles in range), or why not.
    pub fn check(&self) -> std::result::Result<(), String> {
        let finite = |v: Vec3| v.is_finite();
        match self {
            Light::Directional(d) => {
                if !finite(d.direction) || (d.direction.length() - 1.0).abs() > 1e-3 {
                    return Err("the directional light's direction must be a finite, non-zero vector".into());
                }
                if !finite(d.irradiance) || d.irradiance.min_element() < 0.0 {
                    return Err("the directional light's irradiance must be finite and non-negative".into());
                }
            }
            Light::Spot(s) => {
                if !finite(s.position) || !finite(s.direction) || (s.direction.length() - 1.0).abs() > 1e-3 {
                    return Err("the spot light needs a finite position and a non-zero direction".into());
                }
                if !finite(s.intensity) || s.intensity.min_element() < 0.0 {
                    return Err("the spot light's intensity must be finite and non-negative".into());
                }
                if !(s.cutoff_deg > 0.0 && s.cutoff_deg <= 85.0) {
                    return Err(format!("spot cutoff {}° is not in (0, 85]", s.cutoff_deg));
                }
                if !(s.beam_width_deg > 0.0 && s.beam_width_deg <= s.cutoff_deg) {
                    return Err(format!(
                        "spot beam_width {}° is not in (0, cutoff = {}°]",
                        s.beam_width_deg, s.cutoff_deg
                    ));
                }
            }
            Light::Point(p) => {
                if !finite(p.position) {
                    return Err("the point light needs a finite position".into());
                }
                if !finite(p.intensity) || p.intensity.min_element() < 0.0 {
                    return Err("the point light's intensity must be finite and non-negative".into());
                }
            }
        }
        Ok(())
    }
}

/// Which image axis the camera's field of view spans.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FovAxis {
    /// Horizontal (Mitsuba's default).
    #[default]
    X,
    /// Vertical.
    Y,
}

/// A pinhole perspective camera with Mitsuba 3's conventions (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position, world space.
    pub position: Vec3,
    /// A point the camera looks at.
    pub target: Vec3,
    /// Up direction (need not be orthogonal to the view direction, must not be parallel).
    pub up: Vec3,
    /// Full field of view in degrees along `fov_axis`, `(0, 180)`.
    pub fov_deg: f32,
    /// The axis `fov_deg` spans.
    pub fov_axis: FovAxis,
}

impl Camera {
    /// World-to-view matrix (right-handed, looking down −z in view space).
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.position, self.target, self.up)
    }

    /// Vertical field of view in radians for an image of the given aspect (width / height).
    pub fn fov_y(&self, aspect: f32) -> f32 {
        let f = self.fov_deg.to_radians();
        match self.fov_axis {
            FovAxis::Y => f,
            FovAxis::X => 2.0 * ((f * 0.5).tan() / aspect).atan(),
        }
    }

    /// Near and far planes that enclose `bounds` as seen from this camera.
    pub fn depth_range(&self, bounds: &Aabb) -> (f32, f32) {
        let forward = (self.target - self.position).normalize();
        let depths = bounds.corners().map(|c| (c - self.position).dot(forward));
        let max = depths.iter().cloned().fold(f32::MIN, f32::max).max(1e-3);
        let min = depths.iter().cloned().fold(f32::MAX, f32::min);
        let far = max * 1.01;
        let near = (min * 0.99).max(far * 1e-4);
        (near, far)
    }

    /// View-projection matrix (wgpu clip space, depth in `[0, 1]`) for a `width × height` image
    /// whose depth range encloses `bounds`.
    pub fn view_projection(&self, width: u32, height: u32, bounds: &Aabb) -> Mat4 {
        let aspect = width as f32 / height as f32;
        let (near, far) = self.depth_range(bounds);
        Mat4::perspective_rh(self.fov_y(aspect), aspect, near, far) * self.view()
    }

    /// Continuous pixel coordinates (x right, y down, pixel centres at `+0.5`) of a world point,
    /// or `None` if it is behind the camera.
    pub fn project(&self, p: Vec3, width: u32, height: u32, bounds: &Aabb) -> Option<Vec2> {
        let clip = self.view_projection(width, height, bounds) * p.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some(Vec2::new((ndc.x * 0.5 + 0.5) * width as f32, (0.5 - ndc.y * 0.5) * height as f32))
    }
}

/// The default image size a scene asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Film {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// A complete scene: what the renderer draws and what an exporter writes.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Name (the built-in name or the file's `name`).
    pub name: String,
    /// Length unit of all coordinates, e.g. `"mm"` or `"m"` (see the module docs).
    pub unit: String,
    /// Materials, referenced by [`Mesh::material`].
    pub materials: Vec<Material>,
    /// Textures, referenced by [`Material::texture`].
    pub textures: Vec<Texture>,
    /// Meshes.
    pub meshes: Vec<Mesh>,
    /// The lights, 1..=[`MAX_LIGHTS`].
    pub lights: Vec<Light>,
    /// The camera.
    pub camera: Camera,
    /// Default image size.
    pub film: Film,
}

/// The built-in scenes, as `(name, one-line description, scene file source)`.
pub const BUILTIN_SCENES: &[(&str, &str, &str)] = &[
    (
        "cornell",
        "Cornell box (published geometry, mm) lit by a spot light; the tall block casts shadows",
        include_str!("../../scenes/cornell.toml"),
    ),
    (
        "cornell-lamp",
        "`cornell` with a warm point lamp added near the ceiling: two lights of two kinds (mm)",
        include_str!("../../scenes/cornell-lamp.toml"),
    ),
    (
        "room",
        "the thesis' room: sun through a window, a cube and a sphere, coloured walls (m)",
        include_str!("../../scenes/room.toml"),
    ),
];

/// Whether `path` names a model file by its extension.
fn is_model_file(path: &Path) -> bool {
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    matches!(ext.as_deref(), Some("gltf" | "glb" | "obj"))
}

/// The scene a folder holds: its `scene.toml`, or its only model file.
fn scene_in_folder(dir: &Path) -> Result<std::path::PathBuf, SceneError> {
    let io = |message: String| SceneError::Io { path: dir.to_path_buf(), message };
    if dir.join("scene.toml").is_file() {
        return Ok(dir.join("scene.toml"));
    }
    let mut models: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| io(e.to_string()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && is_model_file(p))
        .collect();
    models.sort();
    match models.len() {
        1 => Ok(models.remove(0)),
        0 => Err(io("the folder has no scene.toml and no .gltf, .glb or .obj file".into())),
        n => Err(io(format!("the folder has {n} model files and no scene.toml; name one"))),
    }
}

/// Bounding box of `meshes`.
pub(crate) fn bounds_of(meshes: &[Mesh]) -> Aabb {
    let mut min = Vec3::splat(f32::MAX);
    let mut max = Vec3::splat(f32::MIN);
    for p in meshes.iter().flat_map(|m| m.positions.iter()) {
        min = min.min(*p);
        max = max.max(*p);
    }
    Aabb { min, max }
}

/// Name of the scene `birsm render` uses when none is given.
pub const DEFAULT_SCENE: &str = "cornell";

impl Scene {
    /// A built-in scene by name.
    pub fn builtin(name: &str) -> Result<Scene, SceneError> {
        let (_, _, src) = BUILTIN_SCENES
            .iter()
            .find(|(n, _, _)| *n == name)
            .ok_or_else(|| SceneError::UnknownScene { name: name.to_string(), known: builtin_names() })?;
        SceneFile::parse(src, Path::new(&format!("<built-in {name}>")))?.build(None)
    }

    /// A built-in name, or else a path: a `.toml` scene file, a model file (`.gltf`, `.glb`,
    /// `.obj`; camera and light from the model or the defaults of [`file::default_camera`] and
    /// [`file::default_light`]), or a folder holding a `scene.toml` or exactly one model file.
    pub fn load(name_or_path: &str) -> Result<Scene, SceneError> {
        if BUILTIN_SCENES.iter().any(|(n, _, _)| *n == name_or_path) {
            return Scene::builtin(name_or_path);
        }
        let path = Path::new(name_or_path);
        let looks_like_path = name_or_path.contains(['/', '\\', '.']);
        if !path.exists() && !looks_like_path {
            return Err(SceneError::UnknownScene { name: name_or_path.to_string(), known: builtin_names() });
        }
        let path = if path.is_dir() { scene_in_folder(path)? } else { path.to_path_buf() };
        if is_model_file(&path) {
            let name =
                path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "model".into());
            let file = SceneFile {
                name,
                extends: None,
                unit: "m".into(),
                film: None,
                camera: None,
                light: None,
                lights: Vec::new(),
                materials: Default::default(),
                shapes: vec![ShapeDesc::Model {
                    path: path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
                    scale: 1.0,
                    rotation: [0.0; 3],
                    translate: [0.0; 3],
                    material: None,
                }],
            };
            return file.build(Some(path.parent().unwrap_or(Path::new("."))));
        }
        SceneFile::load(&path)?.build(path.parent())
    }

    /// Bounding box of all meshes.
    pub fn bounds(&self) -> Aabb {
        bounds_of(&self.meshes)
    }

    /// Every triangle's three corners, world space.
    pub fn triangles(&self) -> Vec<[Vec3; 3]> {
        self.meshes
            .iter()
            .flat_map(|m| {
                m.indices.chunks_exact(3).map(move |t| [0, 1, 2].map(|c| m.positions[t[c] as usize]))
            })
            .collect()
    }

    /// Every triangle's diffuse reflectance, in the order of [`Scene::triangles`]: its material's
    /// albedo times the mean of its base-colour texture (decoded from sRGB), for BIRSM's bounces
    /// (`techniques/birsm/bounce`), which reflect light from surface samples and need no UVs.
    pub fn triangle_albedo(&self) -> Vec<Vec3> {
        let means: Vec<Vec3> = self.textures.iter().map(Texture::mean_linear).collect();
        self.meshes
            .iter()
            .flat_map(|m| {
                let material = &self.materials[m.material];
                let texture = material.texture.and_then(|t| means.get(t)).copied().unwrap_or(Vec3::ONE);
                std::iter::repeat_n(material.albedo * texture, m.indices.len() / 3)
            })
            .collect()
    }

    /// Total number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.indices.len() / 3).sum()
    }

    /// Checks everything the renderer relies on; called by the loaders, and by
    /// [`crate::Renderer::new`] for scenes built in code.
    pub fn validate(&self) -> Result<(), SceneError> {
        let bad = |message: String| SceneError::Invalid { scene: self.name.clone(), message };
        let finite = |v: Vec3| v.is_finite();
        if self.meshes.is_empty() {
            return Err(bad("the scene has no geometry".into()));
        }
        for m in &self.materials {
            if !finite(m.albedo) || m.albedo.min_element() < 0.0 || m.albedo.max_element() >= 1.0 {
                return Err(bad(format!(
                    "material '{}' has albedo {:?}; each channel must be in [0, 1)",
                    m.name,
                    m.albedo.to_array()
                )));
            }
        }
        for m in &self.materials {
            if m.texture.is_some_and(|t| t >= self.textures.len()) {
                return Err(bad(format!("material '{}' refers to a missing texture", m.name)));
            }
            if m.alpha_cutoff.is_some_and(|c| !(0.0..=1.0).contains(&c)) || !(0.0..=1.0).contains(&m.alpha) {
                return Err(bad(format!("material '{}' has an alpha or cut-off outside [0, 1]", m.name)));
            }
        }
        for t in &self.textures {
            if t.width == 0 || t.height == 0 || t.rgba.len() != t.width as usize * t.height as usize * 4 {
                return Err(bad(format!(
                    "texture '{}' has {} bytes for {}×{}",
                    t.name,
                    t.rgba.len(),
                    t.width,
                    t.height
                )));
            }
        }
        for mesh in &self.meshes {
            if !mesh.uvs.is_empty() && mesh.uvs.len() != mesh.positions.len() {
                return Err(bad(format!(
                    "mesh '{}' has {} UVs for {} positions",
                    mesh.name,
                    mesh.uvs.len(),
                    mesh.positions.len()
                )));
            }
            if mesh.material >= self.materials.len() {
                return Err(bad(format!("mesh '{}' refers to a missing material", mesh.name)));
            }
            if mesh.normals.len() != mesh.positions.len() {
                return Err(bad(format!(
                    "mesh '{}' has {} normals for {} positions",
                    mesh.name,
                    mesh.normals.len(),
                    mesh.positions.len()
                )));
            }
            if mesh.indices.is_empty() || mesh.indices.len() % 3 != 0 {
                return Err(bad(format!(
                    "mesh '{}' has {} indices, not a positive multiple of 3",
                    mesh.name,
                    mesh.indices.len()
                )));
            }
            if let Some(i) = mesh.indices.iter().find(|&&i| i as usize >= mesh.positions.len()) {
                return Err(bad(format!("mesh '{}' has index {i} out of range", mesh.name)));
            }
            if mesh.positions.iter().any(|p| !finite(*p)) {
                return Err(bad(format!("mesh '{}' has a non-finite position", mesh.name)));
            }
            if mesh.normals.iter().any(|n| !finite(*n) || (n.length() - 1.0).abs() > 1e-3) {
                return Err(bad(format!("mesh '{}' has a normal that is not unit length", mesh.name)));
            }
        }
        let b = self.bounds();
        if b.size().max_element() <= 0.0 {
            return Err(bad("the scene's bounding box is empty".into()));
        }
        let c = &self.camera;
        let forward = c.target - c.position;
        if !(finite(c.position) && finite(c.target) && finite(c.up)) {
            return Err(bad("the camera has a non-finite position, target or up".into()));
        }
        if forward.length() <= 0.0 || forward.cross(c.up).length() <= 1e-6 * forward.length() * c.up.length()
        {
            return Err(bad(
                "the camera's target equals its position or its up is parallel to the view direction".into(),
            ));
        }
        if !(c.fov_deg > 0.0 && c.fov_deg < 180.0) {
            return Err(bad(format!("camera fov {} is not in (0, 180) degrees", c.fov_deg)));
        }
        if self.lights.is_empty() || self.lights.len() > MAX_LIGHTS {
            return Err(bad(format!(
                "the scene has {} lights; 1..={MAX_LIGHTS} are supported",
                self.lights.len()
            )));
        }
        for (i, light) in self.lights.iter().enumerate() {
            light
                .check()
                .map_err(|m| bad(if self.lights.len() > 1 { format!("light {}: {m}", i + 1) } else { m }))?;
        }
        if self.film.width == 0 || self.film.height == 0 {
            return Err(bad("the film size must be positive".into()));
        }
        Ok(())
    }
}

fn builtin_names() -> String {
    BUILTIN_SCENES.iter().map(|(n, _, _)| *n).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_scenes_load_and_equal_their_files() {
        for (name, _, _) in BUILTIN_SCENES {
            let builtin = Scene::builtin(name).unwrap();
            let path = format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
            assert_eq!(Scene::load(&path).unwrap(), builtin, "{name}");
            assert!(builtin.triangle_count() > 10);
        }
    }

    #[test]
    fn cornell_walls_face_inwards_and_blocks_outwards() {
        let s = Scene::builtin("cornell").unwrap();
        let inside = Vec3::new(278.0, 274.0, 280.0);
        for m in &s.meshes {
            let centroid = m.positions.iter().sum::<Vec3>() / m.positions.len() as f32;
            let facing_inside = m.normals[0].dot(inside - centroid) > 0.0;
            let block_centre = match &m.name {
                n if n.starts_with("short") => Some(Vec3::new(186.0, 82.5, 168.5)),
                n if n.starts_with("tall") => Some(Vec3::new(368.5, 165.0, 351.5)),
                _ => None,
            };
            match block_centre {
                Some(c) => assert!(m.normals[0].dot(centroid - c) > 0.0, "{} faces into its block", m.name),
                None => assert!(facing_inside, "{} faces out of the box", m.name),
            }
        }
        assert_eq!(s.unit, "mm");
        assert!((s.camera.fov_deg - 39.3077).abs() < 1e-4);
    }

    #[test]
    fn camera_matches_mitsuba_conventions() {
        let c = Scene::builtin("cornell").unwrap().camera;
        // Square image: the horizontal and vertical fields of view agree.
        assert!((c.fov_y(1.0).to_degrees() - 39.3077).abs() < 1e-3);
        // Wide image, fov on x: the vertical fov is narrower.
        let fy = c.fov_y(2.0);
        assert!(((fy * 0.5).tan() - (19.65385f32.to_radians().tan() / 2.0)).abs() < 1e-5);
        // Image right is forward × up: looking +z with y up, +x world is on the image's left.
        let b = Scene::builtin("cornell").unwrap().bounds();
        let left = c.project(Vec3::new(500.0, 273.0, 300.0), 100, 100, &b).unwrap();
        let top = c.project(Vec3::new(278.0, 500.0, 300.0), 100, 100, &b).unwrap();
        let centre = c.project(Vec3::new(278.0, 273.0, 300.0), 100, 100, &b).unwrap();
        assert!((centre - Vec2::splat(50.0)).length() < 1e-3, "{centre}");
        assert!(left.x < 50.0 && top.y < 50.0);
    }

    /// `extends` keeps the base's geometry, materials and unit and takes the file's lights.
    #[test]
    fn a_scene_extends_a_builtin_and_lists_its_lights() {
        let (base, lamp) = (Scene::builtin("cornell").unwrap(), Scene::builtin("cornell-lamp").unwrap());
        assert_eq!((lamp.name.as_str(), lamp.unit.as_str()), ("cornell-lamp", "mm"));
        assert_eq!(
            (lamp.meshes.clone(), lamp.camera, lamp.film),
            (base.meshes.clone(), base.camera, base.film)
        );
        assert_eq!(lamp.lights[0], base.lights[0], "the spot is kept as it was");
        let Light::Point(p) = lamp.lights[1] else { panic!("a point lamp") };
        assert_eq!(p.position, Vec3::new(170.0, 330.0, 20.0));
        let text = "extends = \"cornell\"\nname = \"dark\"\n[[lights]]\ntype = \"point\"\nposition = [1, 2, 3]\nintensity = 2\n";
        let s = SceneFile::parse(text, Path::new("x.toml")).unwrap().build(None).unwrap();
        assert_eq!(
            s.lights,
            vec![Light::Point(PointLight {
                position: Vec3::new(1.0, 2.0, 3.0),
                intensity: Vec3::splat(2.0)
            })]
        );
    }

    #[test]
    fn spot_falloff_is_mitsubas() {
        let s = SpotLight {
            position: Vec3::ZERO,
            direction: Vec3::NEG_Y,
            intensity: Vec3::ONE,
            cutoff_deg: 40.0,
            beam_width_deg: 20.0,
        };
        let f = |deg: f32| s.falloff(deg.to_radians().cos());
        assert_eq!(f(0.0), 1.0);
        assert_eq!(f(19.9), 1.0);
        assert!((f(30.0) - 0.5).abs() < 1e-4);
        assert!((f(35.0) - 0.25).abs() < 1e-4);
        assert_eq!(f(40.1), 0.0);
    }

    #[test]
    fn bad_scene_files_give_one_line_errors() {
        let src = BUILTIN_SCENES[0].2;
        let cases = [
            ("name = ", "malformed"),
            (&src.replace("type = \"spot\"", "type = \"laser\"") as &str, "malformed"),
            (&src.replace("cutoff = 45.0", "cutoff = 45.0\ncolour = 1"), "malformed"),
            (&src.replace("material = \"red\"", "material = \"pink\""), "unknown material 'pink'"),
            (&src.replace("cutoff = 45.0", "cutoff = 95.0"), "cutoff"),
            (&src.replace("fov = 39.3077", "fov = nan"), "fov"),
            (&src.replace("albedo = [0.63, 0.065, 0.05]", "albedo = [1.5, 0.065, 0.05]"), "albedo"),
            (&src.replace("target = [278.0, 273.0, 0.0]", "target = [278.0, 273.0, -800.0]"), "camera"),
        ];
        let lamp = "\n[[lights]]\ntype = \"point\"\nposition = [1.0, 2.0, 3.0]\nintensity = 5.0\n";
        let many = format!("extends = \"cornell\"\nname = \"x\"\n{}", lamp.repeat(MAX_LIGHTS + 1));
        let both = format!("{src}{lamp}");
        let negative = format!("extends = \"cornell\"\nname = \"x\"\n{}", lamp.replace("5.0", "-5.0"));
        let more_cases = [
            (both.as_str(), "not both"),
            (&many, "9 lights"),
            (&negative, "point light's intensity"),
            ("extends = \"nosuch\"\nname = \"x\"", "names no built-in"),
            ("extends = \"cornell\"\nname = \"x\"\nunit = \"m\"", "differs from cornell's 'mm'"),
        ];
        for (text, needle) in cases.into_iter().chain(more_cases) {
            let err = SceneFile::parse(text, Path::new("x.toml"))
                .and_then(|f| f.build(None))
                .unwrap_err()
                .to_string();
            assert!(err.contains(needle), "'{err}' should mention '{needle}'");
            assert!(!err.contains('\n'), "multi-line error: {err}");
        }
        assert!(matches!(Scene::load("nosuch"), Err(SceneError::UnknownScene { .. })));
        assert!(matches!(Scene::load("/no/such/file.toml"), Err(SceneError::Io { .. })));
    }
}
