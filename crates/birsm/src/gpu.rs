//! The GPU context: instance, adapter, device and queue, with features and limits checked once.
//!
//! The instance honours wgpu's environment variables (`WGPU_BACKEND=vulkan|metal|dx12|gl`,
//! `WGPU_ADAPTER_NAME=<substring>`, `WGPU_POWER_PREF=low|high`), so a user can pick a backend
//! and adapter without recompiling. Only WebGPU-compliant adapters are used: the GL fallback
//! (llvmpipe through EGL) silently mis-samples texture arrays and writes only the first slice of
//! 3D storage textures (README.md, "Backends"), so it is refused with a message that says what
//! to install.

use crate::error::{Error, Result};

/// Limits birsm relies on beyond WebGPU's defaults, checked against the adapter at start-up.
/// Each entry is `(name, need, have)`.
fn required_limits(have: &wgpu::Limits) -> [(&'static str, u64, u64); 4] {
    [
        ("max_texture_dimension_2d", 2048, have.max_texture_dimension_2d as u64),
        ("max_color_attachments", 4, have.max_color_attachments as u64),
        ("max_color_attachment_bytes_per_sample", 32, have.max_color_attachment_bytes_per_sample as u64),
        ("max_storage_buffer_binding_size", 1 << 24, have.max_storage_buffer_binding_size),
    ]
}

/// Features used when the adapter has them; birsm works without each.
fn optional_features() -> wgpu::Features {
    wgpu::Features::TIMESTAMP_QUERY
        | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS
        | wgpu::Features::FLOAT32_FILTERABLE
}

/// An opened GPU: everything a [`crate::Renderer`] needs to create resources and submit work.
///
/// `wgpu::Device` and `wgpu::Queue` are reference-counted handles, so cloning them into passes
/// and renderers is cheap.
#[derive(Debug, Clone)]
pub struct GpuContext {
    /// The wgpu instance the adapter came from.
    pub instance: wgpu::Instance,
    /// The chosen adapter.
    pub adapter: wgpu::Adapter,
    /// The device, opened with the adapter's full limits.
    pub device: wgpu::Device,
    /// The device's queue.
    pub queue: wgpu::Queue,
    /// Adapter name, backend, driver.
    pub info: wgpu::AdapterInfo,
}

impl GpuContext {
    /// Opens the best WebGPU-compliant adapter without a surface (headless). Blocks.
    pub fn new() -> Result<Self> {
        pollster::block_on(Self::new_async(None))
    }

    /// Opens an adapter, optionally one that can present to `surface` (for the viewer).
    pub async fn new_async(surface: Option<&wgpu::Surface<'_>>) -> Result<Self> {
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let adapter = choose_adapter(&instance, backends, surface).await?;
        Self::from_adapter(instance, adapter).await
    }

    /// Opens the best WebGPU-compliant adapter of `instance` that can present to `surface` (the
    /// viewer: the instance must be the one the surface was created from). `backends` are the
    /// instance's, for the error message.
    pub async fn for_surface(
        instance: wgpu::Instance,
        backends: wgpu::Backends,
        surface: &wgpu::Surface<'_>,
    ) -> Result<Self> {
        let adapter = choose_adapter(&instance, backends, Some(surface)).await?;
        Self::from_adapter(instance, adapter).await
    }

    /// Opens a device on an adapter the caller chose, after checking its limits.
    pub async fn from_adapter(instance: wgpu::Instance, adapter: wgpu::Adapter) -> Result<Self> {
        let limits = adapter.limits();
        for (name, need, have) in required_limits(&limits) {
            if have < need {
                return Err(Error::LowLimit { name, have, need });
            }
        }
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("birsm_device"),
                required_features: adapter.features() & optional_features(),
                required_limits: limits,
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await?;
        let info = adapter.get_info();
        Ok(Self { instance, adapter, device, queue, info })
    }

    /// Whether per-pass GPU timestamps are available.
    pub fn has_timestamps(&self) -> bool {
        self.device.features().contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// A multi-line human-readable description: adapter, backend, driver and the limits birsm uses.
    pub fn describe(&self) -> String {
        let l = self.device.limits();
        let i = &self.info;
        let mut s = format!(
            "adapter: {} ({:?})\nbackend: {:?}\ndriver: {} {}\n",
            i.name, i.device_type, i.backend, i.driver, i.driver_info
        );
        s += &format!("timestamp queries: {}\n", if self.has_timestamps() { "yes" } else { "no" });
        s += &format!(
            "float32 filterable: {}\n",
            if self.device.features().contains(wgpu::Features::FLOAT32_FILTERABLE) { "yes" } else { "no" }
        );
        s += "limits:\n";
        for (name, value) in [
            ("max_texture_dimension_2d", l.max_texture_dimension_2d as u64),
            ("max_texture_dimension_3d", l.max_texture_dimension_3d as u64),
            ("max_texture_array_layers", l.max_texture_array_layers as u64),
            ("max_color_attachments", l.max_color_attachments as u64),
            ("max_color_attachment_bytes_per_sample", l.max_color_attachment_bytes_per_sample as u64),
            ("max_storage_textures_per_shader_stage", l.max_storage_textures_per_shader_stage as u64),
            ("max_storage_buffer_binding_size", l.max_storage_buffer_binding_size),
            ("max_buffer_size", l.max_buffer_size),
            ("max_compute_workgroup_size_x", l.max_compute_workgroup_size_x as u64),
            ("max_compute_invocations_per_workgroup", l.max_compute_invocations_per_workgroup as u64),
        ] {
            s += &format!("  {name}: {value}\n");
        }
        s
    }
}

async fn choose_adapter(
    instance: &wgpu::Instance,
    backends: wgpu::Backends,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter> {
    let mut adapters = instance.enumerate_adapters(backends).await;
    if let Some(surface) = surface {
        adapters.retain(|a| a.is_surface_supported(surface));
    }
    if adapters.is_empty() {
        return Err(Error::NoAdapter { backends: format!("{backends:?}") });
    }
    let (compliant, refused): (Vec<_>, Vec<_>) =
        adapters.into_iter().partition(|a| a.get_downlevel_capabilities().is_webgpu_compliant());
    if compliant.is_empty() {
        let found = refused
            .iter()
            .map(|a| {
                let i = a.get_info();
                format!("{} ({:?})", i.name, i.backend)
            })
            .collect::<Vec<_>>()
            .join(", ");
        return Err(Error::DownlevelAdapter { found });
    }
    let wanted_name = std::env::var("WGPU_ADAPTER_NAME").ok().map(|s| s.to_lowercase());
    let low_power = wgpu::PowerPreference::from_env() == Some(wgpu::PowerPreference::LowPower);
    let rank = |t: wgpu::DeviceType| -> u32 {
        use wgpu::DeviceType::*;
        match (t, low_power) {
            (DiscreteGpu, false) | (IntegratedGpu, true) => 0,
            (IntegratedGpu, false) | (DiscreteGpu, true) => 1,
            (VirtualGpu, _) => 2,
            (Cpu, _) => 3,
            (Other, _) => 4,
        }
    };
    let mut candidates: Vec<_> = compliant
        .into_iter()
        .filter(|a| {
            wanted_name.as_ref().is_none_or(|n| a.get_info().name.to_lowercase().contains(n.as_str()))
        })
        .collect();
    if candidates.is_empty() {
        return Err(Error::NoAdapter {
            backends: format!(
                "{backends:?}, none named like WGPU_ADAPTER_NAME={}",
                wanted_name.unwrap_or_default()
            ),
        });
    }
    candidates.sort_by_key(|a| rank(a.get_info().device_type));
    Ok(candidates.remove(0))
}

/// Mesa prints an error line when `XDG_RUNTIME_DIR` is unset (common in containers and CI):
/// points it at a private folder (mode 0700) under the temporary folder. Call it at the start of
/// `main`, before any thread reads the environment.
pub fn ensure_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let dir = std::env::temp_dir().join("birsm-xdg-runtime");
        if std::fs::create_dir_all(&dir).is_ok() {
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
            }
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}

/// Runs `create` inside out-of-memory and validation error scopes, so that a GPU error while
/// allocating or binding (a setting that passes `validate()` but does not fit in memory, a host
/// view of the wrong usage) becomes [`Error::Allocation`] instead of wgpu's default panic.
pub fn creating<T>(device: &wgpu::Device, what: &str, create: impl FnOnce() -> T) -> Result<T> {
    let out_of_memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let value = create();
    let invalid = pollster::block_on(validation.pop());
    let full = pollster::block_on(out_of_memory.pop());
    match invalid.or(full) {
        Some(e) => {
            Err(Error::Allocation { what: what.to_string(), message: e.to_string().replace('\n', " ") })
        }
        None => Ok(value),
    }
}
