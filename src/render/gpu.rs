//! GPU set-up: instance → adapter → device, honouring WGPU_BACKEND and
//! WGPU_ADAPTER_NAME, preferring Vulkan/Metal/DX12 and falling back to GL. Validation
//! errors are captured and returned as values, never panics.

use std::sync::{Arc, Mutex};

use crate::error::{Error, Result};

/// A device and queue plus what was chosen, for messages.
pub(crate) struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    errors: Arc<Mutex<Vec<String>>>,
}

/// Ranks adapters: primary backends (Vulkan, Metal, DX12) before GL, then real GPUs
/// before virtual and CPU ones. Lower is better.
fn rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    let backend = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 0,
        wgpu::Backend::Gl => 1,
        _ => 2,
    };
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    };
    (backend, kind)
}

fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {})", info.name, info.device_type, info.backend)
}

impl Gpu {
    pub fn new() -> Result<Gpu> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        // WGPU_BACKEND decides if set. Otherwise Vulkan/Metal/DX12 first, and GL (EGL)
        // only when none of those has an adapter: probing EGL costs start-up time and
        // prints warnings on headless machines.
        let mut adapters = match wgpu::Backends::from_env() {
            Some(b) => pollster::block_on(instance.enumerate_adapters(b)),
            None => {
                let primary =
                    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::PRIMARY));
                if primary.is_empty() {
                    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::GL))
                } else {
                    primary
                }
            }
        };
        adapters.retain(|a| a.get_info().backend != wgpu::Backend::Noop);
        if adapters.is_empty() {
            let detail = match std::env::var("WGPU_BACKEND") {
                Ok(b) => format!(" for WGPU_BACKEND={b}"),
                Err(_) => String::new(),
            };
            return Err(Error::NoAdapter { detail });
        }
        adapters.sort_by_key(|a| rank(&a.get_info()));
        if let Ok(name) = std::env::var("WGPU_ADAPTER_NAME") {
            let want = name.to_lowercase();
            let all: Vec<String> = adapters.iter().map(|a| describe(&a.get_info())).collect();
            adapters.retain(|a| a.get_info().name.to_lowercase().contains(&want));
            if adapters.is_empty() {
                return Err(Error::NoAdapter {
                    detail: format!(
                        " whose name contains WGPU_ADAPTER_NAME={name:?} (available: {})",
                        all.join("; ")
                    ),
                });
            }
        }
        let mut last_err = String::new();
        for adapter in adapters {
            let info = adapter.get_info();
            let desc = wgpu::DeviceDescriptor {
                label: Some("formation-sim"),
                required_features: wgpu::Features::empty(),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                    .using_resolution(adapter.limits()),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            };
            match pollster::block_on(adapter.request_device(&desc)) {
                Ok((device, queue)) => {
                    let errors = Arc::new(Mutex::new(Vec::new()));
                    let sink = errors.clone();
                    device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
                        if let Ok(mut v) = sink.lock() {
                            v.push(e.to_string());
                        }
                    }));
                    return Ok(Gpu {
                        device,
                        queue,
                        info,
                        errors,
                    });
                }
                Err(e) => last_err = format!("{}: {e}", describe(&info)),
            }
        }
        Err(Error::NoAdapter {
            detail: format!(" that gives a device (last error: {last_err})"),
        })
    }

    /// "name (type, backend)".
    pub(crate) fn adapter_name(&self) -> String {
        describe(&self.info)
    }

    /// Any validation or other error raised since the last call, as an error value.
    pub(crate) fn take_error(&self) -> Result<()> {
        let mut v = self
            .errors
            .lock()
            .map_err(|_| Error::Gpu("error log poisoned".into()))?;
        if v.is_empty() {
            Ok(())
        } else {
            let msg = v.join("\n");
            v.clear();
            Err(Error::Gpu(msg))
        }
    }

    /// Runs `f` inside a validation error scope and returns its error, if any.
    pub(crate) fn scoped<T>(&self, what: &str, f: impl FnOnce(&wgpu::Device) -> T) -> Result<T> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f(&self.device);
        match pollster::block_on(scope.pop()) {
            None => Ok(out),
            Some(e) => Err(Error::Gpu(format!("{what}: {e}"))),
        }
    }
}
