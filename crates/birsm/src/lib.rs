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
