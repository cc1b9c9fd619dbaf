//! The TOML scene file: a human-editable description of camera, light, materials and shapes.
//!
//! The built-in scenes are themselves such files (`crates/birsm/scenes/*.toml`), so the format
//! provably expresses everything they use. The format is documented field by field in
//! `docs/scene-format.md`. Unknown fields are errors, so a typo never passes silently.
//! Shapes are tagged by `type`: `quad`, `box`, `sphere`, and `model` (a glTF or OBJ file, loaded by
//! [`super::model`] with its limits and safety rules).

use super::model::ModelLimits;
use super::{
    shapes, Aabb, Camera, DirectionalLight, Film, FovAxis, Light, Material, Mesh, PointLight, Scene,
    SpotLight, MAX_LIGHTS,
};
use crate::error::SceneError;
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Largest scene file accepted, in bytes.
pub const MAX_SCENE_FILE_BYTES: u64 = 16 << 20;

/// An RGB value written either as one number (grey) or as `[r, g, b]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Rgb {
    /// The same value in all three channels.
    Grey(f32),
    /// Linear red, green, blue.
    Rgb([f32; 3]),
}

impl Rgb {
    fn vec3(self) -> Vec3 {
        match self {
            Rgb::Grey(v) => Vec3::splat(v),
            Rgb::Rgb(c) => Vec3::from(c),
        }
    }
}

/// `[film]`: the default image size.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmDesc {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// `[camera]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    /// Eye position.
    pub position: [f32; 3],
    /// Point looked at.
    pub target: [f32; 3],
    /// Up vector, default `[0, 1, 0]`.
    #[serde(default = "default_up")]
    pub up: [f32; 3],
    /// Field of view in degrees.
    pub fov: f32,
    /// `"x"` (default, horizontal) or `"y"`.
    #[serde(default)]
    pub fov_axis: FovAxis,
}

impl CameraDesc {
    /// The camera this describes.
    pub fn to_camera(&self) -> Camera {
        Camera {
            position: Vec3::from(self.position),
            target: Vec3::from(self.target),
            up: Vec3::from(self.up),
            fov_deg: self.fov,
            fov_axis: self.fov_axis,
        }
    }

    /// The description of `camera` (what the viewer saves).
    pub fn from_camera(camera: &Camera) -> Self {
        CameraDesc {
            position: camera.position.to_array(),
            target: camera.target.to_array(),
            up: camera.up.to_array(),
            fov: camera.fov_deg,
            fov_axis: camera.fov_axis,
        }
    }
}

fn default_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}

/// `[light]` or one `[[lights]]` entry, tagged by `type = "directional" | "spot" | "point"`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum LightDesc {
    /// Mitsuba `directional`.
    Directional {
        /// Direction the light travels in (need not be normalised).
        direction: [f32; 3],
        /// Irradiance perpendicular to the beam, W per unit².
        irradiance: Rgb,
    },
    /// Mitsuba `spot`.
    Spot {
        /// Position.
        position: [f32; 3],
        /// A point on the cone's axis (give this or `direction`).
        target: Option<[f32; 3]>,
        /// The cone's axis (give this or `target`).
        direction: Option<[f32; 3]>,
        /// Intensity on the axis, W/sr.
        intensity: Rgb,
        /// Cone half-angle in degrees, default 20 (Mitsuba's default).
        #[serde(default = "default_cutoff")]
        cutoff: f32,
        /// Fully lit half-angle in degrees, default ¾ of `cutoff` (Mitsuba's default).
        beam_width: Option<f32>,
    },
    /// Mitsuba `point`.
    Point {
        /// Position.
        position: [f32; 3],
        /// Intensity in every direction, W/sr.
        intensity: Rgb,
    },
}

impl LightDesc {
    /// The light this describes, or why it is inconsistent.
    pub fn to_light(&self) -> Result<Light, String> {
        let v = Vec3::from;
        Ok(match self {
            LightDesc::Directional { direction, irradiance } => Light::Directional(DirectionalLight {
                direction: v(*direction).normalize_or_zero(),
                irradiance: irradiance.vec3(),
            }),
            LightDesc::Spot { position, target, direction, intensity, cutoff, beam_width } => {
                let axis = match (target, direction) {
                    (Some(t), None) => v(*t) - v(*position),
                    (None, Some(d)) => v(*d),
                    _ => return Err("the spot light needs exactly one of `target` and `direction`".into()),
                };
                Light::Spot(SpotLight {
                    position: v(*position),
                    direction: axis.normalize_or_zero(),
                    intensity: intensity.vec3(),
                    cutoff_deg: *cutoff,
                    beam_width_deg: beam_width.unwrap_or(0.75 * cutoff),
                })
            }
            LightDesc::Point { position, intensity } => {
                Light::Point(PointLight { position: v(*position), intensity: intensity.vec3() })
            }
        })
    }

    /// The description of `light` (what the viewer saves).
    pub fn from_light(light: &Light) -> Self {
        match light {
            Light::Directional(d) => LightDesc::Directional {
                direction: d.direction.to_array(),
                irradiance: Rgb::Rgb(d.irradiance.to_array()),
            },
            Light::Spot(s) => LightDesc::Spot {
                position: s.position.to_array(),
                target: None,
                direction: Some(s.direction.to_array()),
                intensity: Rgb::Rgb(s.intensity.to_array()),
                cutoff: s.cutoff_deg,
                beam_width: Some(s.beam_width_deg),
            },
            Light::Point(p) => LightDesc::Point {
                position: p.position.to_array(),
                intensity: Rgb::Rgb(p.intensity.to_array()),
            },
        }
    }
}

fn one() -> f32 {
    1.0
}

fn default_cutoff() -> f32 {
    20.0
}

/// `[materials.<name>]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDesc {
    /// Diffuse reflectance, linear RGB in `[0, 1)`.
    pub albedo: Rgb,
}

/// One `[[shapes]]` entry, tagged by `type`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum ShapeDesc {
    /// A planar quadrilateral; corners counter-clockwise seen from its visible side.
    /// A glTF 2.0 (`.gltf`, `.glb`) or Wavefront OBJ file, placed by `scale`, then `rotation`
    /// (degrees about x, then y, then z), then `translate`. Its own materials are used unless
    /// `material` names one of the file's to use everywhere. Its camera and light are used when
    /// the scene file gives none.
    Model {
        /// The model file, relative to the scene file.
        path: String,
        /// Uniform scale, default 1.
        #[serde(default = "one")]
        scale: f32,
        /// Rotation in degrees about x, y, z, default none.
        #[serde(default)]
        rotation: [f32; 3],
        /// Translation, default none.
        #[serde(default)]
        translate: [f32; 3],
        /// A scene-file material replacing all of the model's.
        material: Option<String>,
    },
    Quad {
        /// Material name.
        material: String,
        /// Four coplanar corners.
        corners: [[f32; 3]; 4],
        /// Optional name.
        name: Option<String>,
    },
    /// A box, optionally rotated; faces point outwards (or inwards with `inward = true`).
    Box {
        /// Material name.
        material: String,
        /// Centre.
        center: [f32; 3],
        /// Edge lengths before rotation.
        size: [f32; 3],
        /// Rotation in degrees about x, then y, then z (world axes), default none.
        #[serde(default)]
        rotation: [f32; 3],
        /// Normals face the inside (a room you stand in), default false.
        #[serde(default)]
        inward: bool,
        /// Optional name.
        name: Option<String>,
    },
    /// A UV sphere with smooth normals.
    Sphere {
        /// Material name.
        material: String,
        /// Centre.
        center: [f32; 3],
        /// Radius.
        radius: f32,
        /// Segments around the equator, 8..=512, default 64 (half as many rings).
        #[serde(default = "default_segments")]
        segments: u32,
        /// Optional name.
        name: Option<String>,
    },
}

fn default_segments() -> u32 {
    64
}

/// A parsed scene file, before tessellation.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Scene name.
    pub name: String,
    /// A built-in scene this file adds to (`extends = "cornell"`): its shapes come first, its
    /// materials are kept unless redefined, its unit is kept (this file may only repeat it),
    /// and its film, camera and lights are used unless this file gives its own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extends: Option<String>,
    /// Length unit of every coordinate, e.g. `"mm"` or `"m"`; default `"m"`.
    #[serde(default = "default_unit")]
    pub unit: String,
    /// Default image size, default 512 × 512.
    pub film: Option<FilmDesc>,
    /// The camera (default: a model's, else one framing the scene's box).
    pub camera: Option<CameraDesc>,
    /// The light, for a scene with one (give this or `lights`; default: the models' lights,
    /// else a sun from above).
    pub light: Option<LightDesc>,
    /// The lights, 1..=8 (`[[lights]]`; give this or `light`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lights: Vec<LightDesc>,
    /// Materials by name.
    #[serde(default)]
    pub materials: BTreeMap<String, MaterialDesc>,
    /// Shapes.
    #[serde(default)]
    pub shapes: Vec<ShapeDesc>,
}

fn default_unit() -> String {
    "m".into()
}

impl SceneFile {
    /// Reads and parses a scene file.
    pub fn load(path: &Path) -> Result<SceneFile, SceneError> {
        let io = |message: String| SceneError::Io { path: path.to_path_buf(), message };
        let meta = std::fs::metadata(path).map_err(|e| io(e.to_string()))?;
        if !meta.is_file() {
            return Err(io("not a file".into()));
        }
        if meta.len() > MAX_SCENE_FILE_BYTES {
            return Err(io(format!("{} bytes, more than the limit of {MAX_SCENE_FILE_BYTES}", meta.len())));
        }
        let text = std::fs::read_to_string(path).map_err(|e| io(e.to_string()))?;
        SceneFile::parse(&text, path)
    }

    /// Parses scene-file text (and the built-in scene it `extends`); `path` only names the
    /// source in error messages.
    pub fn parse(text: &str, path: &Path) -> Result<SceneFile, SceneError> {
        let file = Self::parse_one(text, path)?;
        let Some(base_name) = file.extends.clone() else { return Ok(file) };
        let bad = |message: String| SceneError::Invalid { scene: file.name.clone(), message };
        let (_, _, src) = super::BUILTIN_SCENES
            .iter()
            .find(|(n, _, _)| *n == base_name)
            .ok_or_else(|| bad(format!("`extends = \"{base_name}\"` names no built-in scene")))?;
        let mut base = Self::parse_one(src, Path::new(&format!("<built-in {base_name}>")))?;
        if base.extends.is_some() {
            return Err(bad(format!("the built-in scene {base_name} extends another; extend that one")));
        }
        let gives_unit = text.parse::<toml::Table>().is_ok_and(|t| t.contains_key("unit"));
        if gives_unit && file.unit != base.unit {
            return Err(bad(format!("unit '{}' differs from {base_name}'s '{}'", file.unit, base.unit)));
        }
        base.name = file.name;
        base.film = file.film.or(base.film);
        base.camera = file.camera.or(base.camera);
        if file.light.is_some() || !file.lights.is_empty() {
            (base.light, base.lights) = (file.light, file.lights);
        }
        base.materials.extend(file.materials);
        base.shapes.extend(file.shapes);
        Ok(base)
    }

    fn parse_one(text: &str, path: &Path) -> Result<SceneFile, SceneError> {
        toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| {
                    let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                    format!(" (line {line})")
                })
                .unwrap_or_default();
            SceneError::Parse {
                path: path.to_path_buf(),
                message: format!("{}{at}", e.message().trim().replace('\n', "; ")),
            }
        })
    }

    /// Tessellates the shapes, loads the models and resolves names into a validated [`Scene`].
    /// `base` is the folder model paths are relative to (the scene file's).
    pub fn build(&self, base: Option<&Path>) -> Result<Scene, SceneError> {
        self.build_with(base, &ModelLimits::default())
    }

    /// [`SceneFile::build`] with explicit limits on model files.
    pub fn build_with(&self, base: Option<&Path>, limits: &ModelLimits) -> Result<Scene, SceneError> {
        let bad = |message: String| SceneError::Invalid { scene: self.name.clone(), message };
        let v = Vec3::from;
        let materials: Vec<Material> =
            self.materials.iter().map(|(name, m)| Material::diffuse(name.clone(), m.albedo.vec3())).collect();
        let mut meshes = Vec::with_capacity(self.shapes.len());
        let mut materials = materials;
        let mut textures = Vec::new();
        let (mut model_camera, mut model_aspect) = (None, None);
        let mut model_lights: Vec<Light> = Vec::new();
        for shape in &self.shapes {
            let ShapeDesc::Model { path, scale, rotation, translate, material: over } = shape else {
                continue;
            };
            let base = base.ok_or_else(|| {
                bad("model shapes need a scene file on disk (for their relative path)".into())
            })?;
            let file = base.join(path);
            let model = super::model::load(&file, limits)?;
            for r in &model.repairs {
                log::warn!("{}: {r}", file.display());
            }
            let rot = Vec3::from(*rotation) * (std::f32::consts::PI / 180.0);
            let m = glam::Mat4::from_scale_rotation_translation(
                Vec3::splat(*scale),
                glam::Quat::from_euler(glam::EulerRot::ZYX, rot.z, rot.y, rot.x),
                Vec3::from(*translate),
            );
            if !(scale.is_finite() && *scale > 0.0 && m.is_finite()) {
                return Err(bad(format!("model '{path}': scale must be positive and the transform finite")));
            }
            let override_material = match over {
                Some(name) => Some(
                    materials
                        .iter()
                        .position(|mat| &mat.name == name)
                        .ok_or_else(|| bad(format!("model '{path}' uses unknown material '{name}'")))?,
                ),
                None => None,
            };
            let (material_base, texture_base) = (materials.len(), textures.len());
            materials.extend(model.materials.into_iter().map(|mut mat| {
                mat.texture = mat.texture.map(|t| t + texture_base);
                mat
            }));
            textures.extend(model.textures);
            let normal_matrix = glam::Mat3::from_mat4(m).inverse().transpose();
            for mut mesh in model.meshes {
                mesh.positions.iter_mut().for_each(|p| *p = m.transform_point3(*p));
                mesh.normals.iter_mut().for_each(|n| *n = (normal_matrix * *n).normalize());
                mesh.material = override_material.unwrap_or(mesh.material + material_base);
                meshes.push(mesh);
            }
            if model_camera.is_none() {
                model_camera = model.camera.map(|mut c| {
                    c.position = m.transform_point3(c.position);
                    c.target = m.transform_point3(c.target);
                    c.up = m.transform_vector3(c.up);
                    c
                });
                model_aspect = model.aspect;
            }
            model_lights.extend(model.lights.into_iter().map(|l| l.transformed(&m)));
        }
        let material = |name: &str| {
            materials.iter().position(|m| m.name == name).ok_or_else(|| {
                bad(format!(
                    "shape uses unknown material '{name}' (defined: {})",
                    materials.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", ")
                ))
            })
        };
        for (i, shape) in self.shapes.iter().enumerate() {
            let label =
                |kind: &str, name: &Option<String>| name.clone().unwrap_or_else(|| format!("{kind}#{i}"));
            let mesh: Result<Mesh, String> = match shape {
                ShapeDesc::Quad { material: m, corners, name } => {
                    shapes::quad(label("quad", name), corners.map(Vec3::from), material(m)?)
                }
                ShapeDesc::Box { material: m, center, size, rotation, inward, name } => shapes::cuboid(
                    label("box", name),
                    v(*center),
                    v(*size),
                    v(*rotation),
                    *inward,
                    material(m)?,
                ),
                ShapeDesc::Sphere { material: m, center, radius, segments, name } => {
                    shapes::sphere(label("sphere", name), v(*center), *radius, *segments, material(m)?)
                }
                ShapeDesc::Model { .. } => continue,
            };
            meshes.push(mesh.map_err(&bad)?);
        }
        if meshes.is_empty() {
            return Err(bad("the scene has no geometry".into()));
        }
        let bounds = super::bounds_of(&meshes);
        let lights = match (&self.light, self.lights.as_slice()) {
            (Some(_), [_, ..]) => return Err(bad("give either `[light]` or `[[lights]]`, not both".into())),
            (Some(l), []) => vec![l.to_light().map_err(&bad)?],
            (None, []) if model_lights.is_empty() => vec![default_light(&bounds)],
            (None, []) => {
                if model_lights.len() > MAX_LIGHTS {
                    log::warn!(
                        "{}: the models have {} lights; the first {MAX_LIGHTS} are used",
                        self.name,
                        model_lights.len()
                    );
                    model_lights.truncate(MAX_LIGHTS);
                }
                model_lights
            }
            (None, descs) => descs.iter().map(|l| l.to_light().map_err(&bad)).collect::<Result<_, _>>()?,
        };
        let camera = match &self.camera {
            Some(c) => c.to_camera(),
            None => model_camera.unwrap_or_else(|| default_camera(&bounds)),
        };
        let film = match (&self.film, model_aspect) {
            (Some(f), _) => Film { width: f.width, height: f.height },
            (None, Some(a)) if a.is_finite() && (0.1..=10.0).contains(&a) => {
                Film { width: (540.0 * a).round() as u32, height: 540 }
            }
            (None, _) if self.camera.is_none() => Film { width: 960, height: 540 },
            (None, _) => Film { width: 512, height: 512 },
        };
        let scene = Scene {
            name: self.name.clone(),
            unit: self.unit.clone(),
            materials,
            textures,
            meshes,
            lights,
            camera,
            film,
        };
        scene.validate()?;
        Ok(scene)
    }
}

/// The light of a scene file that gives none and whose models have none: a sun 60° high,
/// from a side, with an irradiance of 3 per unit².
pub fn default_light(_bounds: &Aabb) -> Light {
    Light::Directional(DirectionalLight {
        direction: Vec3::new(-0.35, -1.0, -0.2).normalize(),
        irradiance: Vec3::splat(3.0),
    })
}

/// The camera of a scene file that gives none and whose models have none: outside the box's
/// +z face, looking at its centre, 60° vertical field of view, the whole box in view.
pub fn default_camera(bounds: &Aabb) -> Camera {
    let c = bounds.center();
    let radius = 0.5 * bounds.size().length();
    let fov: f32 = 60.0;
    let distance = radius / (0.5 * fov.to_radians()).tan();
    Camera {
        position: c + Vec3::new(0.3, 0.25, 1.0).normalize() * distance,
        target: c,
        up: Vec3::Y,
        fov_deg: fov,
        fov_axis: FovAxis::Y,
    }
}
