//! Per-pass time of the frame recipe, two ways ([`TimingMode`]):
//!
//! - `Gpu`: timestamp queries written between the passes (`TIMESTAMP_QUERY` +
//!   `TIMESTAMP_QUERY_INSIDE_ENCODERS`); for real GPUs.
//! - `CpuPerPass`: each pass is submitted on its own and waited for, and the CPU clock measures
//!   it. On a CPU device (lavapipe) the GPU work *is* CPU work and this is exact, whereas
//!   lavapipe's timestamps between passes were seen to land on the wrong passes (its compute
//!   work is not finished when the next timestamp is taken).

use crate::error::{Error, Result};

/// Most timestamps per frame.
const MAX_MARKS: u32 = 32;

/// How per-pass times are taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimingMode {
    /// GPU timestamps between passes.
    Gpu,
    /// One submission per pass, waited for, timed by the CPU clock.
    CpuPerPass,
}

impl TimingMode {
    /// `CpuPerPass` on CPU adapters, else `Gpu` where the device has timestamps inside
    /// encoders, else `CpuPerPass`.
    pub fn best_for(device: &wgpu::Device, info: &wgpu::AdapterInfo) -> TimingMode {
        let needed = wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS;
        if info.device_type != wgpu::DeviceType::Cpu && device.features().contains(needed) {
            TimingMode::Gpu
        } else {
            TimingMode::CpuPerPass
        }
    }
}

/// Times of one frame: `begin`, then one `mark` after each pass.
#[derive(Debug)]
pub struct PassTimer {
    mode: TimingMode,
    queries: Option<wgpu::QuerySet>,
    resolve: Option<wgpu::Buffer>,
    readback: Option<wgpu::Buffer>,
    period_ns: f32,
    labels: Vec<&'static str>,
    cpu_last: std::time::Instant,
    cpu_times: Vec<f64>,
}

impl PassTimer {
    /// A timer in `mode`, or `None` if the device cannot do it.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, mode: TimingMode) -> Option<Self> {
        let cpu = Self {
            mode,
            queries: None,
            resolve: None,
            readback: None,
            period_ns: 0.0,
            labels: Vec::new(),
            cpu_last: std::time::Instant::now(),
            cpu_times: Vec::new(),
        };
        if mode == TimingMode::CpuPerPass {
            return Some(cpu);
        }
        let needed = wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS;
        if !device.features().contains(needed) {
            return None;
        }
        let size = MAX_MARKS as u64 * 8;
        Some(Self {
            mode,
            cpu_last: std::time::Instant::now(),
            cpu_times: Vec::new(),
            queries: Some(device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("birsm_timing_queries"),
                ty: wgpu::QueryType::Timestamp,
                count: MAX_MARKS,
            })),
            resolve: Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("birsm_timing_resolve"),
                size,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })),
            readback: Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("birsm_timing_readback"),
                size,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            })),
            period_ns: queue.get_timestamp_period(),
            labels: Vec::new(),
        })
    }

    /// The mode.
    pub fn mode(&self) -> TimingMode {
        self.mode
    }

    /// Starts a frame (CPU mode: call after the previous frame's work has finished).
    pub fn begin(&mut self, encoder: &mut wgpu::CommandEncoder) {
        self.labels.clear();
        self.cpu_times.clear();
        self.cpu_last = std::time::Instant::now();
        if let Some(q) = &self.queries {
            encoder.write_timestamp(q, 0);
        }
    }

    /// Ends the pass `label`. In CPU mode the work recorded so far is submitted and waited for,
    /// and `encoder` is replaced by a fresh one.
    pub fn mark(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        label: &'static str,
    ) {
        if (self.labels.len() as u32) + 1 >= MAX_MARKS {
            return;
        }
        self.labels.push(label);
        match (&self.queries, self.mode) {
            (Some(q), TimingMode::Gpu) => encoder.write_timestamp(q, self.labels.len() as u32),
            _ => {
                let fresh = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("birsm_frame_encoder"),
                });
                let done = std::mem::replace(encoder, fresh);
                queue.submit([done.finish()]);
                let _ = device.poll(wgpu::PollType::wait_indefinitely());
                let now = std::time::Instant::now();
                self.cpu_times.push((now - self.cpu_last).as_secs_f64() * 1e3);
                self.cpu_last = now;
            }
        }
    }

    /// Copies the frame's timestamps for reading (GPU mode).
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        if let (Some(q), Some(resolve), Some(readback)) = (&self.queries, &self.resolve, &self.readback) {
            let n = self.labels.len() as u32 + 1;
            encoder.resolve_query_set(q, 0..n, resolve, 0);
            encoder.copy_buffer_to_buffer(resolve, 0, readback, 0, n as u64 * 8);
        }
    }

    /// Milliseconds per pass of the last frame. Blocks until the GPU is done.
    pub fn read(&self, device: &wgpu::Device) -> Result<Vec<(&'static str, f64)>> {
        let Some(readback) = &self.readback else {
            return Ok(self.labels.iter().copied().zip(self.cpu_times.iter().copied()).collect());
        };
        let n = self.labels.len() as u64 + 1;
        let slice = readback.slice(0..n * 8);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| Error::Readback(e.to_string()))?;
        rx.recv().map_err(|e| Error::Readback(e.to_string()))?.map_err(|e| Error::Readback(e.to_string()))?;
        let ticks: Vec<u64> = {
            let view = slice.get_mapped_range().map_err(|e| Error::Readback(e.to_string()))?;
            bytemuck::pod_collect_to_vec(&view)
        };
        readback.unmap();
        Ok(self
            .labels
            .iter()
            .enumerate()
            .map(|(i, l)| (*l, ticks[i + 1].saturating_sub(ticks[i]) as f64 * self.period_ns as f64 * 1e-6))
            .collect())
    }
}

/// Records a frame's passes into one command encoder: each under a debug group of its name,
/// listed in order, and timed when a [`PassTimer`] is given — the bookkeeping of the frame
/// recipe ([`crate::Renderer::render`]) and of [`crate::gi::Gi`] in one place.
pub struct Recorder<'a> {
    device: &'a wgpu::Device,
    queue: &'a wgpu::Queue,
    encoder: &'a mut wgpu::CommandEncoder,
    timer: Option<&'a mut PassTimer>,
    ran: Vec<&'static str>,
}

impl<'a> Recorder<'a> {
    /// Starts a frame in `encoder` (and the timer's frame).
    pub fn new(
        device: &'a wgpu::Device,
        queue: &'a wgpu::Queue,
        encoder: &'a mut wgpu::CommandEncoder,
        mut timer: Option<&'a mut PassTimer>,
    ) -> Self {
        if let Some(t) = timer.as_deref_mut() {
            t.begin(encoder);
        }
        Self { device, queue, encoder, timer, ran: Vec::new() }
    }

    /// Records pass `name` (one of [`crate::renderer::PASS_NAMES`]) with `record`.
    pub fn pass(&mut self, name: &'static str, record: impl FnOnce(&mut wgpu::CommandEncoder)) {
        self.encoder.push_debug_group(name);
        record(self.encoder);
        self.encoder.pop_debug_group();
        self.ran.push(name);
        if let Some(t) = self.timer.as_deref_mut() {
            t.mark(self.device, self.queue, self.encoder, name);
        }
    }

    /// Records work that is not a pass of its own (a clear): neither listed nor timed.
    pub fn untimed(&mut self, record: impl FnOnce(&mut wgpu::CommandEncoder)) {
        record(self.encoder);
    }

    /// Ends the frame (resolves the timestamps); returns the passes recorded, in order.
    pub fn finish(self) -> Vec<&'static str> {
        if let Some(t) = self.timer {
            t.resolve(self.encoder);
        }
        self.ran
    }
}

impl std::fmt::Debug for Recorder<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder").field("ran", &self.ran).field("timed", &self.timer.is_some()).finish()
    }
}
