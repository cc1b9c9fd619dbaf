//! # birsm — Bilinear Interpolated Reflective Shadow Maps
//!
//! Real-time one-bounce diffuse indirect light for wgpu renderers, after the 2011 thesis
//! "Real-time indirect lighting" (Yıldız Technical University), beside the techniques it is
//! measured against: the GPU context ([`GpuContext`]), the scene model ([`scene`]: TOML scene
//! files, glTF and OBJ models), the frame recipe ([`Renderer::render`]) and its techniques
//! ([`techniques`]: `direct`, `rsm`, `birsm`, `lpv`), view files ([`view`]), and the tools to
//! judge them ([`compare`] against Mitsuba 3, [`timing`] per pass).
//!
//! ```no_run
//! let gpu = birsm::GpuContext::new()?;
//! let scene = birsm::Scene::builtin("cornell")?;
//! let size = (scene.film.width, scene.film.height);
//! let mut frame = birsm::Offscreen::new(&gpu, scene, birsm::RenderSettings::default(), size)?;
//! frame.render()?;
//! frame.read_display()?.write_png("cornell.png".as_ref())?;
//! # Ok::<(), birsm::Error>(())
//! ```

pub mod compare;
pub mod debug;
pub mod error;
pub mod export;
pub mod gi;
pub mod gpu;
pub mod gpu_scene;
pub mod image_io;
pub mod memory;
pub mod offscreen;
pub mod passes;
pub mod ranges;
pub mod renderer;
pub mod scene;
pub mod settings;
pub mod shaders;
pub mod techniques;
pub mod timing;
pub mod uniforms;
pub mod view;

pub use error::{Error, Result, SceneError};
pub use gpu::GpuContext;
pub use image_io::{HdrImage, LdrImage};
pub use offscreen::Offscreen;
pub use renderer::Renderer;
pub use scene::{Camera, Light, Scene};
pub use settings::{RenderSettings, ShadowSettings, Technique, Tonemap};

/// The modules form layers, each using only those below it (and itself), so the crate reads
/// bottom-up without cycles: a change to a lower module never needs an upper one to compile.
#[cfg(test)]
mod layering_tests {
    /// Bottom to top.
    const LAYERS: &[&[&str]] = &[
        &["error"],
        &["ranges", "memory", "timing"],
        &["scene", "image_io"],
        &["gpu"],
        &["gpu_scene"],
        &["shaders"],
        &["uniforms"],
        &["passes"],
        &["techniques"],
        &["settings"],
        &["gi"],
        &["renderer"],
        &["offscreen"],
        &["compare", "debug", "export", "view"],
    ];

    fn layer(module: &str) -> usize {
        LAYERS
            .iter()
            .position(|l| l.contains(&module))
            .unwrap_or_else(|| panic!("module `{module}` has no layer"))
    }

    /// The module a `crate::Name` re-export at the root comes from.
    fn root_item(name: &str) -> &'static str {
        match name {
            "Error" | "Result" | "SceneError" => "error",
            "GpuContext" => "gpu",
            "HdrImage" | "LdrImage" => "image_io",
            "Offscreen" => "offscreen",
            "Renderer" => "renderer",
            "Camera" | "Light" | "Scene" => "scene",
            "RenderSettings" | "ShadowSettings" | "Technique" | "Tonemap" => "settings",
            _ => panic!("`crate::{name}`: which module is it from?"),
        }
    }

    fn files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                files(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }

    #[test]
    fn every_module_uses_only_the_layers_below_it() {
        let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut all = Vec::new();
        files(&src, &mut all);
        let mut checked = 0;
        for path in all {
            let rel = path.strip_prefix(&src).unwrap();
            let first = rel.components().next().unwrap().as_os_str().to_str().unwrap();
            let module = first.trim_end_matches(".rs");
            if module == "lib" {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            // Code only: comments (docs included) may name any module.
            for line in text.lines().map(|l| l.split("//").next().unwrap()) {
                for (i, _) in line.match_indices("crate::") {
                    let name: String =
                        line[i + 7..].chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                    let target =
                        if name.starts_with(char::is_uppercase) { root_item(&name) } else { name.as_str() };
                    if target == module || target.is_empty() {
                        continue;
                    }
                    assert!(
                        layer(target) < layer(module),
                        "{}: `{module}` uses `crate::{name}` ({target}), which is not below it in LAYERS",
                        rel.display()
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 100, "only {checked} uses seen: is the scan broken?");
    }
}
