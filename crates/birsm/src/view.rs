//! View files: settings, and optionally the scene, camera and lights, in one TOML file that both
//! `birsm render --settings FILE` and `birsm-viewer --settings FILE` read and the viewer writes,
//! so that a view found interactively can be rendered again from the command line.
//!
//! ```toml
//! scene = "cornell"          # optional: a built-in name or a scene file path
//!
//! [settings]                 # a RenderSettings; every field optional (defaults as documented)
//! technique = "birsm"
//! exposure = 0.5
//! [settings.birsm]
//! transfers = 16
//!
//! [camera]                   # optional: replaces the scene's camera (scene-file syntax)
//! position = [278, 273, -800]
//! target = [278, 273, 0]
//! fov = 39.3
//!
//! [[lights]]                 # optional: replace the scene's lights (scene-file syntax;
//! type = "spot"              # `[light]` for one light also works)
//! position = [278, 548, 280]
//! direction = [0, -1, 0]
//! intensity = 4e5
//! ```

use crate::error::{Error, Result, SceneError};
use crate::scene::file::{CameraDesc, LightDesc};
use crate::scene::Scene;
use crate::settings::RenderSettings;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Largest view file accepted, in bytes.
pub const MAX_VIEW_FILE_BYTES: u64 = 1 << 20;

/// The contents of a view file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewFile {
    /// A built-in scene name or a scene-file path; `None` keeps whatever scene the caller picks.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scene: Option<String>,
    /// Render settings.
    #[serde(default)]
    pub settings: RenderSettings,
    /// A camera replacing the scene's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub camera: Option<CameraDesc>,
    /// One light replacing the scene's (give this or `lights`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub light: Option<LightDesc>,
    /// Lights replacing the scene's, 1..=8 (what the viewer writes).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lights: Vec<LightDesc>,
}

impl PartialEq for CameraDesc {
    fn eq(&self, other: &Self) -> bool {
        self.to_camera() == other.to_camera()
    }
}

impl PartialEq for LightDesc {
    fn eq(&self, other: &Self) -> bool {
        self.to_light() == other.to_light()
    }
}

impl ViewFile {
    /// Reads and parses a view file.
    pub fn load(path: &Path) -> Result<ViewFile> {
        let io = |message: String| Error::from(SceneError::Io { path: path.to_path_buf(), message });
        let meta = std::fs::metadata(path).map_err(|e| io(e.to_string()))?;
        if !meta.is_file() {
            return Err(io("not a file".into()));
        }
        if meta.len() > MAX_VIEW_FILE_BYTES {
            return Err(io(format!("{} bytes, more than the limit of {MAX_VIEW_FILE_BYTES}", meta.len())));
        }
        let text = std::fs::read_to_string(path).map_err(|e| io(e.to_string()))?;
        ViewFile::parse(&text, path)
    }

    /// Parses view-file text; `path` only names the source in error messages.
    pub fn parse(text: &str, path: &Path) -> Result<ViewFile> {
        toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| format!(" (line {})", text[..s.start.min(text.len())].matches('\n').count() + 1))
                .unwrap_or_default();
            Error::from(SceneError::Parse {
                path: path.to_path_buf(),
                message: format!("{}{at}", e.message().trim().replace('\n', "; ")),
            })
        })
    }

    /// The file's TOML text.
    pub fn to_toml(&self) -> String {
        let body = toml::to_string(self).expect("a view file always serialises");
        format!("# birsm view file: `birsm render --settings FILE` renders this view\n{body}")
    }

    /// Writes the file.
    pub fn save(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_toml())
            .map_err(|e| Error::WriteImage { path: path.to_path_buf(), message: e.to_string() })
    }

    /// Replaces `scene`'s camera and lights by the file's, where it has them, and validates.
    pub fn apply_to(&self, scene: &mut Scene) -> Result<()> {
        let invalid =
            |message: String| Error::from(SceneError::Invalid { scene: scene.name.clone(), message });
        if let Some(camera) = &self.camera {
            scene.camera = camera.to_camera();
        }
        let lights: Vec<&LightDesc> = self.light.iter().chain(&self.lights).collect();
        if self.light.is_some() && !self.lights.is_empty() {
            return Err(invalid("the view file gives both `[light]` and `[[lights]]`".into()));
        }
        if !lights.is_empty() {
            scene.lights = lights
                .iter()
                .map(|l| l.to_light())
                .collect::<std::result::Result<_, _>>()
                .map_err(invalid)?;
        }
        scene.validate()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_view_reads_back_equal() {
        let scene = Scene::builtin("cornell").unwrap();
        let mut settings = RenderSettings::default().with_preset(crate::techniques::birsm::Preset::Thesis);
        settings.exposure = 1.25;
        let view = ViewFile {
            scene: Some("cornell".into()),
            settings,
            camera: Some(CameraDesc::from_camera(&scene.camera)),
            light: None,
            lights: scene.lights.iter().map(LightDesc::from_light).collect(),
        };
        let back = ViewFile::parse(&view.to_toml(), Path::new("t.toml")).unwrap();
        assert_eq!(back, view);
        let mut other = Scene::builtin("cornell").unwrap();
        other.camera.position.x += 100.0;
        back.apply_to(&mut other).unwrap();
        assert_eq!(other.camera, scene.camera);
        assert_eq!(other.lights, scene.lights);
    }

    #[test]
    fn partial_settings_keep_defaults_and_typos_are_errors() {
        let v = ViewFile::parse(
            "[settings]\ntechnique = \"rsm\"\n[settings.birsm]\ntransfers = 9\n",
            Path::new("t"),
        )
        .unwrap();
        assert_eq!(v.settings.technique, crate::Technique::Rsm);
        assert_eq!(v.settings.birsm.transfers, 9);
        assert_eq!(v.settings.birsm.slices, crate::techniques::birsm::BirsmSettings::default().slices);
        let e = ViewFile::parse("[settings]\ntechnqiue = \"rsm\"\n", Path::new("t")).unwrap_err().to_string();
        assert!(e.contains("technqiue") && e.contains("line 2"), "{e}");
    }
}
