//! What a running renderer holds: live wgpu objects and the process' resident memory.
//!
//! A frame must give back what it takes: after warm-up, rendering more frames (with the light
//! moving) or switching settings back and forth must leave [`LiveObjects`] where it was and
//! resident memory flat. `birsm soak` prints both over time; the leak tests assert them.
//!
//! The object counts are wgpu-hal's internal counters (`Device::get_internal_counters`, the
//! workspace builds wgpu with its `counters` feature): every buffer, texture, view, bind group,
//! pipeline, query set, command encoder and fence that exists on the device, including wgpu's
//! own (staging buffers, the queue's fences and pooled command encoders). Textures are
//! followed by their views and by `texture_memory`: wgpu-hal 30's Vulkan backend counts a
//! texture when it is destroyed but not when it is created (`create_texture` never adds), so
//! its texture count only falls; it has no count of memory allocations either.

/// Live objects of one device, as counted by wgpu-hal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct LiveObjects {
    /// Buffers (ours, and wgpu's staging buffers).
    pub buffers: i64,
    /// Texture views.
    pub texture_views: i64,
    /// Bind groups.
    pub bind_groups: i64,
    /// Bind-group layouts.
    pub bind_group_layouts: i64,
    /// Pipeline layouts.
    pub pipeline_layouts: i64,
    /// Render pipelines.
    pub render_pipelines: i64,
    /// Compute pipelines.
    pub compute_pipelines: i64,
    /// Samplers.
    pub samplers: i64,
    /// Shader modules.
    pub shader_modules: i64,
    /// Query sets.
    pub query_sets: i64,
    /// Command encoders (wgpu pools and reuses them).
    pub command_encoders: i64,
    /// Fences.
    pub fences: i64,
    /// Bytes of device memory held by buffers.
    pub buffer_memory: i64,
    /// Bytes of device memory held by textures.
    pub texture_memory: i64,
}

impl LiveObjects {
    /// The counts of `device` now.
    pub fn of(device: &wgpu::Device) -> Self {
        let c = device.get_internal_counters().hal;
        let n = |c: &wgpu::wgt::InternalCounter| c.read() as i64;
        Self {
            buffers: n(&c.buffers),
            texture_views: n(&c.texture_views),
            bind_groups: n(&c.bind_groups),
            bind_group_layouts: n(&c.bind_group_layouts),
            pipeline_layouts: n(&c.pipeline_layouts),
            render_pipelines: n(&c.render_pipelines),
            compute_pipelines: n(&c.compute_pipelines),
            samplers: n(&c.samplers),
            shader_modules: n(&c.shader_modules),
            query_sets: n(&c.query_sets),
            command_encoders: n(&c.command_encoders),
            fences: n(&c.fences),
            buffer_memory: n(&c.buffer_memory),
            texture_memory: n(&c.texture_memory),
        }
    }

    /// Whether the build counts at all (wgpu's `counters` feature): a device always has its
    /// queue's fence.
    pub fn counted(&self) -> bool {
        self.fences > 0 || self.buffers > 0
    }

    /// The object counts by name (not the byte totals).
    pub fn objects(&self) -> [(&'static str, i64); 12] {
        [
            ("buffers", self.buffers),
            ("texture_views", self.texture_views),
            ("bind_groups", self.bind_groups),
            ("bind_group_layouts", self.bind_group_layouts),
            ("pipeline_layouts", self.pipeline_layouts),
            ("render_pipelines", self.render_pipelines),
            ("compute_pipelines", self.compute_pipelines),
            ("samplers", self.samplers),
            ("shader_modules", self.shader_modules),
            ("query_sets", self.query_sets),
            ("command_encoders", self.command_encoders),
            ("fences", self.fences),
        ]
    }

    /// The counts that differ between `self` and `later`, as `name a → b`, joined by commas;
    /// empty when they agree (byte totals included).
    pub fn differences(&self, later: &LiveObjects) -> String {
        let mut out: Vec<String> = self
            .objects()
            .iter()
            .zip(later.objects())
            .filter(|(a, b)| a.1 != b.1)
            .map(|(a, b)| format!("{} {} → {}", a.0, a.1, b.1))
            .collect();
        for (name, a, b) in [
            ("buffer_memory", self.buffer_memory, later.buffer_memory),
            ("texture_memory", self.texture_memory, later.texture_memory),
        ] {
            if a != b {
                out.push(format!("{name} {a} → {b} bytes"));
            }
        }
        out.join(", ")
    }

    /// One line: `buffers 41, texture_views 37, …, device memory 123.4 MB`.
    pub fn summary(&self) -> String {
        let mut s: Vec<String> =
            self.objects().iter().filter(|(_, v)| *v != 0).map(|(k, v)| format!("{k} {v}")).collect();
        s.push(format!("device memory {:.1} MB", (self.buffer_memory + self.texture_memory) as f64 / 1e6));
        s.join(", ")
    }
}

/// The process' resident memory in bytes (`VmRSS` of `/proc/self/status`), `None` where the
/// system has no such file (not Linux).
pub fn resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: u64 = line.trim_start_matches("VmRSS:").trim().trim_end_matches("kB").trim().parse().ok()?;
    Some(kb * 1024)
}

#[cfg(test)]
mod tests {
    #[test]
    fn resident_memory_is_read_on_linux() {
        if cfg!(target_os = "linux") {
            let rss = super::resident_bytes().expect("VmRSS in /proc/self/status");
            assert!(rss > 1 << 20 && rss < 1 << 40, "{rss}");
        }
    }
}
