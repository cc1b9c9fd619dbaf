//! The library's error type. Every fallible public function returns [`Result`].

use std::path::PathBuf;

/// Everything that can go wrong in birsm, each variant a one-line, user-facing message.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// No adapter at all was found.
    #[error(
        "no GPU adapter found (backends tried: {backends}); install Mesa's software Vulkan driver \
         with `apt-get install -y mesa-vulkan-drivers`, or run ./scripts/setup.sh"
    )]
    NoAdapter {
        /// The backends the instance was created with.
        backends: String,
    },
    /// Adapters exist, but none is WebGPU-compliant (typically the GL fallback on llvmpipe).
    #[error(
        "only downlevel adapters found ({found}), which birsm does not support; install Mesa's \
         software Vulkan driver with `apt-get install -y mesa-vulkan-drivers`, or pick another \
         backend with WGPU_BACKEND"
    )]
    DownlevelAdapter {
        /// `name (backend)` of every adapter that was refused.
        found: String,
    },
    /// `request_device` failed.
    #[error("could not open the GPU device: {0}")]
    RequestDevice(#[from] wgpu::RequestDeviceError),
    /// The adapter's limit is below what birsm needs.
    #[error("the adapter's limit {name} is {have}, birsm needs at least {need}")]
    LowLimit {
        /// Name of the `wgpu::Limits` field.
        name: &'static str,
        /// What the adapter offers.
        have: u64,
        /// What birsm needs.
        need: u64,
    },
    /// A scene could not be built, loaded or validated.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A setting is out of its documented range or beyond the device's limits.
    #[error("invalid settings: {0}")]
    InvalidSettings(String),
    /// Reading back a GPU buffer failed.
    #[error("the GPU could not create {what}: {message}")]
    Allocation {
        /// What was being created.
        what: String,
        /// wgpu's error (out of memory, or a validation error such as an input of the wrong
        /// usage or size).
        message: String,
    },

    #[error("GPU readback failed: {0}")]
    Readback(String),
    /// Reading an image file failed.
    #[error("could not read {path}: {message}")]
    ReadImage {
        /// The file that was being read.
        path: PathBuf,
        /// Why it failed.
        message: String,
    },
    /// Writing an image file failed.
    #[error("could not write {path}: {message}")]
    WriteImage {
        /// The file that was being written.
        path: PathBuf,
        /// Why it failed.
        message: String,
    },
}

impl Error {
    /// Whether no usable adapter was found (what binaries report with exit code 3).
    pub fn is_no_adapter(&self) -> bool {
        matches!(self, Error::NoAdapter { .. } | Error::DownlevelAdapter { .. })
    }
}

/// Errors of scene construction, parsing and validation.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// A built-in scene name that does not exist and is not a file either.
    #[error("unknown scene '{name}' (built-in scenes: {known}; or give a path to a .toml scene file)")]
    UnknownScene {
        /// What the user asked for.
        name: String,
        /// The built-in names.
        known: String,
    },
    /// The scene file could not be read.
    #[error("cannot read scene file {path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        message: String,
    },
    /// The scene file is not valid TOML or does not match the format.
    #[error("malformed scene file {path}: {message}")]
    Parse {
        /// The file (or `<built-in name>`).
        path: PathBuf,
        /// The parser's message, on one line.
        message: String,
    },
    /// A model file (glTF, OBJ) or something it references is malformed, unsafe or too large.
    #[error("cannot load model {path}: {message}")]
    Model {
        /// The model file.
        path: PathBuf,
        /// What is wrong, on one line.
        message: String,
    },
    /// The scene parsed but describes something impossible (NaN, zero-size, bad reference…).
    #[error("invalid scene '{scene}': {message}")]
    Invalid {
        /// The scene's name.
        scene: String,
        /// What is wrong.
        message: String,
    },
}

/// Shorthand for `std::result::Result<T, birsm::Error>`.
pub type Result<T, E = Error> = std::result::Result<T, E>;
