//! Model files: glTF 2.0 (`.gltf` with external or embedded `data:` buffers and images, `.glb`)
//! through the `gltf` crate, and Wavefront OBJ/MTL through `tobj`, turned into the scene model.
//!
//! Files are untrusted. Every external reference must stay inside the model's folder (no `..`,
//! no absolute paths, no URL schemes, no symlink leading out); sizes and counts are bounded by
//! [`ModelLimits`]; every accessor is checked against its buffer before it is read. What is
//! repaired rather than refused, each counted in [`Model::repairs`]:
//! - missing normals → flat normals (what the glTF spec asks for); zero or non-finite normals →
//!   the face normal;
//! - zero-area triangles → dropped (a mesh left empty is dropped);
//! - albedos ≥ 1 (glTF's white is 1.0) → clamped to 0.99, since the renderer takes `[0, 1)`;
//! - an OBJ whose `.mtl` file is missing, or a material without a colour → albedo 0.5 grey.
//!
//! Conventions: glTF is +Y up, metres, its `KHR_lights_punctual` intensities (lux, candela) are
//! taken as the renderer's irradiance and intensity unscaled (a point light's `range` is
//! ignored: its light falls off as 1/d² everywhere, as Mitsuba's does). Orthographic cameras
//! are not supported and are skipped (with a repair note). OBJ texture `v` runs up the
//! image and is flipped.

use super::{Camera, DirectionalLight, FovAxis, Light, Material, Mesh, PointLight, SpotLight, Texture};
use crate::error::SceneError;
use glam::{Mat3, Mat4, Vec2, Vec3};
use std::path::{Component, Path, PathBuf};

/// Bounds on what a model file may ask for, so that a hostile file cannot exhaust memory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelLimits {
    /// Largest model file and largest referenced buffer or image file, bytes. Default 1 GiB.
    pub max_file_bytes: u64,
    /// Largest sum of all files and decoded images, bytes. Default 4 GiB.
    pub max_total_bytes: u64,
    /// Most vertices after loading. Default 20 million.
    pub max_vertices: usize,
    /// Most triangles. Default 20 million.
    pub max_triangles: usize,
    /// Largest texture width or height, texels. Default 8192.
    pub max_texture_side: u32,
    /// Most textures. Default 1024.
    pub max_textures: usize,
    /// Deepest node hierarchy (deeper is taken for a cycle). Default 64.
    pub max_node_depth: usize,
    /// Most node instances visited. Default 1 million.
    pub max_nodes: usize,
}

impl Default for ModelLimits {
    fn default() -> Self {
        Self {
            max_file_bytes: 1 << 30,
            max_total_bytes: 4 << 30,
            max_vertices: 20_000_000,
            max_triangles: 20_000_000,
            max_texture_side: 8192,
            max_textures: 1024,
            max_node_depth: 64,
            max_nodes: 1_000_000,
        }
    }
}

/// A loaded model in its own space: what a scene file's `model` shape places.
#[derive(Debug, Clone, Default)]
pub struct Model {
    /// Meshes; `material` indexes [`Model::materials`].
    pub meshes: Vec<Mesh>,
    /// Materials; `texture` indexes [`Model::textures`].
    pub materials: Vec<Material>,
    /// Textures.
    pub textures: Vec<Texture>,
    /// The first camera, if the file has one.
    pub camera: Option<Camera>,
    /// The file's punctual lights, in node order.
    pub lights: Vec<Light>,
    /// Aspect ratio (width / height) of the camera, if given.
    pub aspect: Option<f32>,
    /// What was repaired, one line each (see the module docs).
    pub repairs: Vec<String>,
}

/// Highest albedo a loaded material gets.
const MAX_ALBEDO: f32 = 0.99;
/// Albedo of materials without a colour.
const DEFAULT_ALBEDO: f32 = 0.5;

fn err(path: &Path, message: impl Into<String>) -> SceneError {
    SceneError::Model { path: path.to_path_buf(), message: message.into() }
}

/// Loads a `.gltf`, `.glb` or `.obj` file.
pub fn load(path: &Path, limits: &ModelLimits) -> Result<Model, SceneError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    let bytes = read_limited(path, limits.max_file_bytes).map_err(|m| err(path, m))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let mut budget = Budget { left: limits.max_total_bytes.saturating_sub(bytes.len() as u64) };
    let mut model = match ext.as_deref() {
        Some("gltf") | Some("glb") => load_gltf(&bytes, base, limits, &mut budget),
        Some("obj") => load_obj(&bytes, base, limits, &mut budget),
        _ => Err("unknown model type (expected .gltf, .glb or .obj)".to_string()),
    }
    .map_err(|m| err(path, m))?;
    finish(&mut model, limits).map_err(|m| err(path, m))?;
    Ok(model)
}

/// Loads a glTF or GLB held in memory; external references resolve inside `base`.
pub fn load_gltf_slice(bytes: &[u8], base: &Path, limits: &ModelLimits) -> Result<Model, SceneError> {
    let mut budget = Budget { left: limits.max_total_bytes };
    let where_ = base.join("<memory>.gltf");
    let mut model = load_gltf(bytes, base, limits, &mut budget).map_err(|m| err(&where_, m))?;
    finish(&mut model, limits).map_err(|m| err(&where_, m))?;
    Ok(model)
}

struct Budget {
    left: u64,
}

impl Budget {
    fn take(&mut self, bytes: u64, what: &str) -> Result<(), String> {
        if bytes > self.left {
            return Err(format!("{what} would pass the limit on total bytes (ModelLimits::max_total_bytes)"));
        }
        self.left -= bytes;
        Ok(())
    }
}

fn read_limited(path: &Path, max: u64) -> Result<Vec<u8>, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read: {e}"))?;
    if !meta.is_file() {
        return Err("not a file".into());
    }
    if meta.len() > max {
        return Err(format!("{} bytes, more than the limit of {max}", meta.len()));
    }
    std::fs::read(path).map_err(|e| format!("cannot read: {e}"))
}

/// Decodes `%XX` escapes of a URI.
fn percent_decode(uri: &str) -> Result<String, String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3).unwrap_or(&[])).unwrap_or("");
            let v = u8::from_str_radix(hex, 16).map_err(|_| format!("bad escape in URI '{uri}'"))?;
            out.push(v);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("URI '{uri}' is not UTF-8"))
}

/// The file a relative reference names inside `base`, refusing anything that leaves it.
pub fn resolve_inside(base: &Path, reference: &str) -> Result<PathBuf, String> {
    let decoded = percent_decode(reference)?;
    let refused = || format!("reference '{reference}' leaves the model's folder; refused");
    if decoded.contains("://")
        || decoded.starts_with('/')
        || decoded.starts_with('\\')
        || decoded.contains(':')
    {
        return Err(refused());
    }
    let rel = Path::new(&decoded);
    if rel.components().any(|c| !matches!(c, Component::Normal(_) | Component::CurDir)) {
        return Err(refused());
    }
    let joined = base.join(rel);
    let canonical_base = std::fs::canonicalize(base).map_err(|e| format!("model folder: {e}"))?;
    let canonical = std::fs::canonicalize(&joined).map_err(|e| format!("'{reference}' is missing: {e}"))?;
    if !canonical.starts_with(&canonical_base) {
        return Err(refused());
    }
    Ok(canonical)
}

/// The bytes of a `data:` URI.
fn data_uri(uri: &str) -> Result<Vec<u8>, String> {
    use base64::Engine;
    let rest = &uri[5..];
    let (meta, payload) = rest.split_once(',').ok_or("malformed data URI (no ',')")?;
    if !meta.ends_with(";base64") {
        return Err("data URIs must be base64".into());
    }
    base64::engine::general_purpose::STANDARD
        .decode(payload.trim())
        .map_err(|e| format!("bad base64 in a data URI: {e}"))
}

/// The bytes a glTF URI refers to: a data URI, or a file inside `base`.
fn uri_bytes(uri: &str, base: &Path, limits: &ModelLimits, budget: &mut Budget) -> Result<Vec<u8>, String> {
    let bytes = if uri.starts_with("data:") {
        data_uri(uri)?
    } else {
        let path = resolve_inside(base, uri)?;
        read_limited(&path, limits.max_file_bytes).map_err(|m| format!("'{uri}': {m}"))?
    };
    budget.take(
        bytes.len() as u64,
        &format!("'{}'", if uri.starts_with("data:") { "data URI" } else { uri }),
    )?;
    Ok(bytes)
}

fn decode_image(
    bytes: &[u8],
    name: String,
    limits: &ModelLimits,
    budget: &mut Budget,
) -> Result<Texture, String> {
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("image '{name}': {e}"))?;
    let mut l = image::Limits::default();
    l.max_image_width = Some(limits.max_texture_side);
    l.max_image_height = Some(limits.max_texture_side);
    l.max_alloc = Some(budget.left.min(1 << 31));
    reader.limits(l);
    let img = reader
        .decode()
        .map_err(|e| match e {
            image::ImageError::Limits(l) => format!(
                "image '{name}' is too large ({l}; limits: {} texels a side, the total bytes left)",
                limits.max_texture_side
            ),
            e => format!("image '{name}': {e}"),
        })?
        .to_rgba8();
    budget.take(img.as_raw().len() as u64, &format!("image '{name}'"))?;
    Ok(Texture { name, width: img.width(), height: img.height(), rgba: img.into_raw() })
}

fn clamp_albedo(c: Vec3, repairs: &mut Vec<String>, name: &str) -> Vec3 {
    if !c.is_finite() {
        repairs.push(format!("material '{name}': non-finite colour replaced by {DEFAULT_ALBEDO}"));
        return Vec3::splat(DEFAULT_ALBEDO);
    }
    let clamped = c.clamp(Vec3::ZERO, Vec3::splat(MAX_ALBEDO));
    if clamped != c {
        repairs.push(format!("material '{name}': albedo {:?} clamped to [0, {MAX_ALBEDO}]", c.to_array()));
    }
    clamped
}

/// The glTF extensions birsm reads (a file may require these). Every other extension is
/// ignored where a file only uses it, and refused where it requires it (docs/scene-format.md).
pub const READ_EXTENSIONS: &[&str] = &["KHR_lights_punctual"];

fn load_gltf(bytes: &[u8], base: &Path, limits: &ModelLimits, budget: &mut Budget) -> Result<Model, String> {
    let raw = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| format!("not valid glTF: {e}"))?;
    // gltf-json's validator indexes the accessors of POSITION attributes without checking them
    // (found by tests/fuzz.rs): check every attribute's accessor index first.
    let json = raw.document.into_json();
    // An extension the file requires changes what its data means (Draco-compressed meshes,
    // quantised attributes, …): refuse it by name rather than misread it.
    if let Some(ext) = json.extensions_required.iter().find(|e| !READ_EXTENSIONS.contains(&e.as_str())) {
        return Err(format!("the file requires the glTF extension {ext}, which birsm does not read"));
    }
    for (m, mesh) in json.meshes.iter().enumerate() {
        for p in &mesh.primitives {
            if p.attributes.values().any(|a| a.value() >= json.accessors.len()) {
                return Err(format!("mesh {m} refers to a missing accessor"));
            }
        }
    }
    let document = gltf::Document::from_json(json).map_err(|e| format!("not valid glTF: {e}"))?;
    let gltf = gltf::Gltf { document, blob: raw.blob };
    let doc = &gltf.document;
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in doc.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => {
                gltf.blob.clone().ok_or("a buffer refers to the GLB chunk, which is missing")?
            }
            gltf::buffer::Source::Uri(uri) => uri_bytes(uri, base, limits, budget)?,
        };
        if data.len() < b.length() {
            return Err(format!(
                "buffer {} has {} bytes, fewer than its declared {}",
                b.index(),
                data.len(),
                b.length()
            ));
        }
        buffers.push(data);
    }
    let mut model = Model::default();
    if doc.images().len() > limits.max_textures {
        return Err(format!("{} images, more than the limit of {}", doc.images().len(), limits.max_textures));
    }
    for image in doc.images() {
        let name = image.name().map(str::to_string).unwrap_or_else(|| format!("image #{}", image.index()));
        let data = match image.source() {
            gltf::image::Source::View { view, .. } => {
                let buffer = &buffers[view.buffer().index()];
                let end = view.offset().checked_add(view.length()).filter(|&e| e <= buffer.len());
                let end = end.ok_or_else(|| format!("image '{name}' lies outside its buffer"))?;
                buffer[view.offset()..end].to_vec()
            }
            gltf::image::Source::Uri { uri, .. } => uri_bytes(uri, base, limits, budget)?,
        };
        model.textures.push(decode_image(&data, name, limits, budget)?);
    }
    for m in doc.materials() {
        let name =
            m.name().map(str::to_string).unwrap_or_else(|| format!("material #{}", m.index().unwrap_or(0)));
        model.materials.push(gltf_material(&m, name, &mut model.repairs));
    }
    // Primitives without a material use the glTF default (white), appended last.
    let default_material = model.materials.len();
    model.materials.push(Material::diffuse("default", Vec3::splat(MAX_ALBEDO)));

    let scene = doc.default_scene().or_else(|| doc.scenes().next()).ok_or("the file has no scene")?;
    let mut visited = 0usize;
    // Depth first in document order (roots and children pushed in reverse): the first camera
    // and the lights' order are the file's.
    let mut stack: Vec<(gltf::Node, Mat4, usize)> = scene.nodes().map(|n| (n, Mat4::IDENTITY, 0)).collect();
    stack.reverse();
    while let Some((node, parent, depth)) = stack.pop() {
        visited += 1;
        if visited > limits.max_nodes {
            return Err(format!("more than {} node instances (ModelLimits::max_nodes)", limits.max_nodes));
        }
        if depth > limits.max_node_depth {
            return Err(format!("node hierarchy deeper than {} (a cycle?)", limits.max_node_depth));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(format!("node {} has a non-finite transform", node.index()));
        }
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                let name = format!("{}#{}", mesh.name().unwrap_or("mesh"), prim.index());
                let material = prim.material().index().unwrap_or(default_material);
                use gltf::mesh::Mode;
                if !matches!(prim.mode(), Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
                    model
                        .repairs
                        .push(format!("primitive '{name}' is points or lines, not surface; skipped"));
                    continue;
                }
                if let Some(m) = gltf_primitive(&prim, &buffers, world, name, material, limits)? {
                    model.meshes.push(m);
                }
            }
        }
        if model.camera.is_none() {
            if let Some(camera) = node.camera() {
                match camera.projection() {
                    gltf::camera::Projection::Perspective(p) => {
                        let eye = world.transform_point3(Vec3::ZERO);
                        let forward = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
                        let up = world.transform_vector3(Vec3::Y).normalize_or_zero();
                        model.camera = Some(Camera {
                            position: eye,
                            target: eye + forward,
                            up,
                            fov_deg: p.yfov().to_degrees(),
                            fov_axis: FovAxis::Y,
                        });
                        model.aspect = p.aspect_ratio();
                    }
                    gltf::camera::Projection::Orthographic(_) => {
                        model.repairs.push("an orthographic camera was skipped".into());
                    }
                }
            }
        }
        if let Some(light) = node.light() {
            let colour = Vec3::from(light.color()) * light.intensity();
            let position = world.transform_point3(Vec3::ZERO);
            let direction = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
            use gltf::khr_lights_punctual::Kind;
            model.lights.push(match light.kind() {
                Kind::Directional => Light::Directional(DirectionalLight { direction, irradiance: colour }),
                Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                    let cutoff = outer_cone_angle.to_degrees().clamp(0.1, 85.0);
                    Light::Spot(SpotLight {
                        position,
                        direction,
                        intensity: colour,
                        cutoff_deg: cutoff,
                        beam_width_deg: inner_cone_angle.to_degrees().clamp(0.05, cutoff),
                    })
                }
                Kind::Point => Light::Point(PointLight { position, intensity: colour }),
            });
        }
        let children: Vec<_> = node.children().collect();
        for child in children.into_iter().rev() {
            stack.push((child, world, depth + 1));
        }
    }
    Ok(model)
}

fn gltf_material(m: &gltf::Material, name: String, repairs: &mut Vec<String>) -> Material {
    let pbr = m.pbr_metallic_roughness();
    let f = pbr.base_color_factor();
    let albedo = clamp_albedo(Vec3::new(f[0], f[1], f[2]), repairs, &name);
    let texture = pbr.base_color_texture().map(|t| t.texture().source().index());
    if pbr.base_color_texture().is_some_and(|t| t.tex_coord() != 0) {
        repairs.push(format!("material '{name}': texture coordinate set > 0 read as set 0"));
    }
    let alpha_cutoff = match m.alpha_mode() {
        gltf::material::AlphaMode::Opaque => None,
        gltf::material::AlphaMode::Mask => Some(m.alpha_cutoff().unwrap_or(0.5)),
        gltf::material::AlphaMode::Blend => {
            repairs.push(format!("material '{name}': alpha blending drawn as a 0.5 cut-out"));
            Some(0.5)
        }
    };
    Material {
        name,
        albedo,
        texture,
        alpha_cutoff,
        alpha: if f[3].is_finite() { f[3].clamp(0.0, 1.0) } else { 1.0 },
    }
}

/// Checks that `accessor`'s elements lie inside its buffer (the `gltf` reader slices without
/// checking).
fn check_accessor(a: &gltf::Accessor, buffers: &[Vec<u8>], what: &str) -> Result<(), String> {
    if a.sparse().is_some() {
        return Err(format!("{what}: sparse accessors are not supported"));
    }
    let view = a.view().ok_or_else(|| format!("{what}: accessor without a buffer view"))?;
    let buffer = &buffers[view.buffer().index()];
    let view_end = view.offset().checked_add(view.length()).filter(|&e| e <= buffer.len());
    view_end.ok_or_else(|| format!("{what}: buffer view lies outside its buffer"))?;
    let size = a.size();
    let stride = view.stride().unwrap_or(size).max(size);
    if a.count() == 0 {
        return Ok(());
    }
    let end = (a.count() - 1)
        .checked_mul(stride)
        .and_then(|v| v.checked_add(a.offset()))
        .and_then(|v| v.checked_add(size))
        .filter(|&e| e <= view.length());
    end.map(|_| ())
        .ok_or_else(|| format!("{what}: accessor of {} elements overruns its buffer view", a.count()))
}

/// The component types and shape the `gltf` reader accepts for an attribute: on others it
/// panics (`unreachable!` in `Reader::read_indices` and `read_tex_coords`) or reads the bytes
/// as f32s (`read_positions`, `read_normals`).
fn check_accessor_type(
    a: &gltf::Accessor,
    what: &str,
    types: &[gltf::accessor::DataType],
    dimensions: gltf::accessor::Dimensions,
) -> Result<(), String> {
    if !types.contains(&a.data_type()) || a.dimensions() != dimensions {
        return Err(format!(
            "{what}: accessor of {:?} {:?}, where glTF allows {dimensions:?} of {types:?}",
            a.dimensions(),
            a.data_type()
        ));
    }
    Ok(())
}

fn gltf_primitive(
    prim: &gltf::Primitive,
    buffers: &[Vec<u8>],
    world: Mat4,
    name: String,
    material: usize,
    limits: &ModelLimits,
) -> Result<Option<Mesh>, String> {
    let positions_accessor =
        prim.get(&gltf::Semantic::Positions).ok_or_else(|| format!("primitive '{name}' has no positions"))?;
    check_accessor(&positions_accessor, buffers, &name)?;
    use gltf::accessor::{DataType, Dimensions};
    check_accessor_type(
        &positions_accessor,
        &format!("primitive '{name}' positions"),
        &[DataType::F32],
        Dimensions::Vec3,
    )?;
    if positions_accessor.count() > limits.max_vertices {
        return Err(format!("primitive '{name}' has more than {} vertices", limits.max_vertices));
    }
    let attributes: [(_, &[DataType], _); 2] = [
        (gltf::Semantic::Normals, &[DataType::F32], Dimensions::Vec3),
        (gltf::Semantic::TexCoords(0), &[DataType::U8, DataType::U16, DataType::F32], Dimensions::Vec2),
    ];
    for (semantic, types, dimensions) in attributes {
        if let Some(a) = prim.get(&semantic) {
            check_accessor(&a, buffers, &name)?;
            check_accessor_type(&a, &format!("primitive '{name}' {semantic:?}"), types, dimensions)?;
            if a.count() != positions_accessor.count() {
                return Err(format!(
                    "primitive '{name}': {semantic:?} has {} elements for {} positions",
                    a.count(),
                    positions_accessor.count()
                ));
            }
        }
    }
    if let Some(a) = prim.indices() {
        check_accessor(&a, buffers, &name)?;
        let types = [DataType::U8, DataType::U16, DataType::U32];
        check_accessor_type(&a, &format!("primitive '{name}' indices"), &types, Dimensions::Scalar)?;
        if a.count() / 3 > limits.max_triangles {
            return Err(format!("primitive '{name}' has more than {} triangles", limits.max_triangles));
        }
    }
    let reader = prim.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
    let positions: Vec<Vec3> = reader.read_positions().ok_or("no positions")?.map(Vec3::from).collect();
    let normals: Option<Vec<Vec3>> = reader.read_normals().map(|n| n.map(Vec3::from).collect());
    let uvs: Option<Vec<Vec2>> = reader.read_tex_coords(0).map(|t| t.into_f32().map(Vec2::from).collect());
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..positions.len() as u32).collect(),
    };
    let indices = triangle_list(prim.mode(), &indices);
    if let Some(bad) = indices.iter().find(|&&i| i as usize >= positions.len()) {
        return Err(format!(
            "primitive '{name}' has index {bad}, out of range for {} vertices",
            positions.len()
        ));
    }
    if positions.iter().any(|p| !p.is_finite()) {
        return Err(format!("primitive '{name}' has a NaN or infinite position"));
    }
    let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
    let flip = world.determinant() < 0.0;
    let raw = RawMesh {
        name,
        positions: positions.iter().map(|p| world.transform_point3(*p)).collect(),
        normals: normals.map(|ns| ns.iter().map(|n| normal_matrix * *n).collect()),
        uvs,
        indices,
        material,
        flip,
    };
    Ok(raw.build())
}

/// A triangle list from the indices of a triangle list, strip or fan (glTF 2.0 §3.7.2.1:
/// strip triangle i is (i, i+1, i+2) for even i and (i, i+2, i+1) for odd i, keeping every
/// triangle's winding; fan triangle i is (i+1, i+2, 0)).
fn triangle_list(mode: gltf::mesh::Mode, indices: &[u32]) -> Vec<u32> {
    use gltf::mesh::Mode;
    let n = indices.len();
    match mode {
        Mode::TriangleStrip => (0..n.saturating_sub(2))
            .flat_map(|i| {
                let (b, c) = if i % 2 == 0 { (i + 1, i + 2) } else { (i + 2, i + 1) };
                [indices[i], indices[b], indices[c]]
            })
            .collect(),
        Mode::TriangleFan => {
            (0..n.saturating_sub(2)).flat_map(|i| [indices[i + 1], indices[i + 2], indices[0]]).collect()
        }
        _ => indices.to_vec(),
    }
}

/// Triangles as read, before repairs.
struct RawMesh {
    name: String,
    positions: Vec<Vec3>,
    normals: Option<Vec<Vec3>>,
    uvs: Option<Vec<Vec2>>,
    indices: Vec<u32>,
    material: usize,
    flip: bool,
}

impl RawMesh {
    /// Drops zero-area triangles, fixes winding after mirroring transforms, fills in flat normals
    /// (per-triangle vertices) where the file has none, and normalises given ones.
    fn build(self) -> Option<Mesh> {
        let mut mesh = Mesh {
            name: self.name,
            positions: Vec::new(),
            normals: Vec::new(),
            uvs: Vec::new(),
            indices: Vec::new(),
            material: self.material,
        };
        let has_uv = self.uvs.is_some();
        let mut remap = std::collections::HashMap::new();
        for t in self.indices.chunks_exact(3) {
            let mut tri = [t[0], t[1], t[2]];
            if self.flip {
                tri.swap(1, 2);
            }
            let [a, b, c] = tri.map(|i| self.positions[i as usize]);
            let face = (b - a).cross(c - a);
            let extent = (b - a).length().max((c - a).length());
            if !face.is_finite() || face.length() <= 1e-12 * extent * extent {
                continue;
            }
            let face_n = face.normalize();
            for &i in &tri {
                let idx = match &self.normals {
                    // Shared vertices keep their (normalised) file normal.
                    Some(ns) => *remap.entry(i).or_insert_with(|| {
                        let n = ns[i as usize];
                        let n = if n.is_finite() && n.length() > 1e-12 { n.normalize() } else { face_n };
                        mesh.positions.push(self.positions[i as usize]);
                        mesh.normals.push(n);
                        if let Some(uv) = &self.uvs {
                            mesh.uvs.push(uv[i as usize]);
                        }
                        (mesh.positions.len() - 1) as u32
                    }),
                    None => {
                        mesh.positions.push(self.positions[i as usize]);
                        mesh.normals.push(face_n);
                        if let Some(uv) = &self.uvs {
                            mesh.uvs.push(uv[i as usize]);
                        }
                        (mesh.positions.len() - 1) as u32
                    }
                };
                mesh.indices.push(idx);
            }
        }
        if has_uv && mesh.uvs.iter().any(|uv| !uv.is_finite()) {
            for uv in &mut mesh.uvs {
                if !uv.is_finite() {
                    *uv = Vec2::ZERO;
                }
            }
        }
        (!mesh.indices.is_empty()).then_some(mesh)
    }
}

fn load_obj(bytes: &[u8], base: &Path, limits: &ModelLimits, budget: &mut Budget) -> Result<Model, String> {
    let mtl_error = std::cell::RefCell::new(None::<String>);
    let mtl_missing = std::cell::Cell::new(false);
    let options =
        tobj::LoadOptions { triangulate: true, single_index: true, ignore_points: true, ignore_lines: true };
    let (models, materials) = tobj::load_obj_buf(&mut std::io::Cursor::new(bytes), &options, |mtl: &Path| {
        let reference = mtl.to_string_lossy();
        let path = match resolve_inside(base, &reference) {
            Ok(p) => p,
            Err(e) if e.contains("is missing") => {
                mtl_missing.set(true);
                return Err(tobj::LoadError::OpenFileFailed);
            }
            Err(e) => {
                *mtl_error.borrow_mut() = Some(e);
                return Err(tobj::LoadError::OpenFileFailed);
            }
        };
        let data = read_limited(&path, limits.max_file_bytes).map_err(|e| {
            *mtl_error.borrow_mut() = Some(format!("'{reference}': {e}"));
            tobj::LoadError::OpenFileFailed
        })?;
        tobj::load_mtl_buf(&mut std::io::Cursor::new(data))
    })
    .map_err(|e| format!("not a valid OBJ file: {e}"))?;
    if let Some(e) = mtl_error.into_inner() {
        return Err(e);
    }
    let mut model = Model::default();
    let obj_materials = match materials {
        Ok(m) => m,
        Err(_) => {
            if mtl_missing.get() {
                model
                    .repairs
                    .push(format!("the .mtl file is missing: every material gets albedo {DEFAULT_ALBEDO}"));
            }
            Vec::new()
        }
    };
    let mut texture_of = std::collections::HashMap::<String, usize>::new();
    for m in &obj_materials {
        let albedo = match m.diffuse {
            Some(kd) => clamp_albedo(Vec3::from(kd), &mut model.repairs, &m.name),
            None => Vec3::splat(DEFAULT_ALBEDO),
        };
        let texture = match &m.diffuse_texture {
            Some(file) if !file.trim().is_empty() => {
                let file = file.trim().to_string();
                if let Some(&t) = texture_of.get(&file) {
                    Some(t)
                } else {
                    if model.textures.len() >= limits.max_textures {
                        return Err(format!("more than {} textures", limits.max_textures));
                    }
                    let data = uri_bytes(&file, base, limits, budget)?;
                    model.textures.push(decode_image(&data, file.clone(), limits, budget)?);
                    texture_of.insert(file, model.textures.len() - 1);
                    Some(model.textures.len() - 1)
                }
            }
            _ => None,
        };
        model.materials.push(Material {
            name: m.name.clone(),
            albedo,
            texture,
            alpha_cutoff: None,
            alpha: 1.0,
        });
    }
    let default_material = model.materials.len();
    model.materials.push(Material::diffuse("default", Vec3::splat(DEFAULT_ALBEDO)));
    let mut total_vertices = 0usize;
    for m in models {
        let mesh = &m.mesh;
        let count = mesh.positions.len() / 3;
        total_vertices += count;
        if total_vertices > limits.max_vertices {
            return Err(format!("more than {} vertices", limits.max_vertices));
        }
        let positions: Vec<Vec3> =
            mesh.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect();
        if positions.iter().any(|p| !p.is_finite()) {
            return Err(format!("object '{}' has a NaN or infinite position", m.name));
        }
        let normals = (mesh.normals.len() == mesh.positions.len())
            .then(|| mesh.normals.chunks_exact(3).map(|n| Vec3::new(n[0], n[1], n[2])).collect());
        let uvs = (mesh.texcoords.len() == count * 2)
            .then(|| mesh.texcoords.chunks_exact(2).map(|t| Vec2::new(t[0], 1.0 - t[1])).collect());
        if let Some(bad) = mesh.indices.iter().find(|&&i| i as usize >= count) {
            return Err(format!("object '{}' has index {bad}, out of range", m.name));
        }
        let material = mesh.material_id.filter(|&i| i < obj_materials.len()).unwrap_or(default_material);
        let raw = RawMesh {
            name: m.name.clone(),
            positions,
            normals,
            uvs,
            indices: mesh.indices.clone(),
            material,
            flip: false,
        };
        if let Some(mesh) = raw.build() {
            model.meshes.push(mesh);
        }
    }
    Ok(model)
}

/// Checks the whole model against the limits and notes dropped triangles.
fn finish(model: &mut Model, limits: &ModelLimits) -> Result<(), String> {
    if model.meshes.is_empty() {
        return Err("the model has no triangles".into());
    }
    let vertices: usize = model.meshes.iter().map(|m| m.positions.len()).sum();
    let triangles: usize = model.meshes.iter().map(|m| m.indices.len() / 3).sum();
    if vertices > limits.max_vertices || triangles > limits.max_triangles {
        return Err(format!(
            "{vertices} vertices and {triangles} triangles pass the limits ({} and {})",
            limits.max_vertices, limits.max_triangles
        ));
    }
    for m in &mut model.materials {
        if m.texture.is_some_and(|t| t >= model.textures.len()) {
            return Err(format!("material '{}' refers to a missing image", m.name));
        }
    }
    let before = model.lights.len();
    model.lights.retain(|l| l.check().is_ok());
    if model.lights.len() < before {
        model.repairs.push(format!(
            "{} of the file's lights were unusable (zero direction, negative colour or a bad cone) and were skipped",
            before - model.lights.len()
        ));
    }
    if let Some(c) = &model.camera {
        if !(c.fov_deg > 0.0 && c.fov_deg < 180.0)
            || c.up.length() < 0.5
            || (c.target - c.position).length() < 0.5
        {
            model.repairs.push("the file's camera was unusable and was skipped".into());
            model.camera = None;
        }
    }
    Ok(())
}
