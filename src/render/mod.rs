//! The off-screen wgpu renderer. It knows nothing of the control law: it draws
//! [`crate::frame::Frame`]s through [`scene::build`] and reads the pixels back.

pub mod camera;
pub mod gpu;
pub mod primitives;
pub mod readback;
pub mod scene;
pub mod settings;
pub mod style;
pub mod text;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};

use wgpu::util::DeviceExt;

use crate::error::{Error, Result};
use gpu::Gpu;
use primitives::{Globals, GlyphInstance, Kind, ShapeInstance};
use readback::RowPadding;
use scene::{Backdrop, GridTile, Scene};
use style::Style;
use text::Atlas;

/// Readback buffers in flight: while the CPU builds frame k, the GPU may still be
/// drawing k − 1 and copying k − 2. [`Renderer::with_spare_readbacks`] adds more for
/// consumers that hold on to [`Readback`]s (the PNG writers).
const IN_FLIGHT: usize = 3;
/// Frames still drawing when one is handed out: frame k − 2 comes out after frame k
/// is submitted.
const GPU_DEPTH: usize = IN_FLIGHT - 1;

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

struct Slot {
    buffer: wgpu::Buffer,
    pending: Option<Pending>,
    /// Disconnects when the [`Readback`] handed out from this buffer is dropped.
    lease: Option<mpsc::Receiver<()>>,
}

/// How long the renderer waits for a sink to release a frame it holds before giving up
/// (a PNG writer takes milliseconds; only a stuck sink takes this long).
const RELEASE_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(60);

/// One frame's pixels, read straight from the mapped staging buffer: padded RGBA rows
/// (see [`RowPadding`]). Never copied on the CPU; the renderer reuses the buffer only
/// once this is dropped.
struct Readback {
    // Field order matters: the view must be gone before the lease ends.
    view: wgpu::BufferView,
    _lease: mpsc::Sender<()>,
    /// Frames handed out and not yet dropped, over all lanes.
    alive: Arc<AtomicUsize>,
}

impl Drop for Readback {
    fn drop(&mut self) {
        self.alive.fetch_sub(1, Ordering::AcqRel);
    }
}

/// A finished frame: frame number `k` and its pixels, which stay in the GPU's staging
/// buffer until every clone is dropped. Cheap to clone, and may be sent to another
/// thread and read there (as the PNG writers do); a consumer that keeps frames must
/// say how many ([`Renderer::new`]'s `held`), or the renderer reports an error instead
/// of waiting for a buffer that never comes back.
#[derive(Clone)]
pub struct FramePixels {
    pub k: usize,
    pub pad: RowPadding,
    pixels: Arc<Readback>,
}

impl FramePixels {
    /// The padded RGBA rows, `pad.padded` bytes apart.
    pub fn rows(&self) -> &[u8] {
        &self.pixels.view
    }

    /// Tight RGB rows (for encoders that want them).
    pub fn unpad_rgb(&self, dst: &mut Vec<u8>) {
        self.pad.unpad_rgb(self.rows(), dst)
    }

    /// Tight RGBA rows.
    pub fn unpad_rgba(&self, dst: &mut Vec<u8>) {
        self.pad.unpad_rgba(self.rows(), dst)
    }
}

impl AsRef<[u8]> for FramePixels {
    fn as_ref(&self) -> &[u8] {
        self.rows()
    }
}

struct Pending {
    tag: u64,
    index: wgpu::SubmissionIndex,
    mapped: mpsc::Receiver<std::result::Result<(), wgpu::BufferAsyncError>>,
}

/// One device drawing frames into its own off-screen `Rgba8UnormSrgb` texture, with
/// several frames in flight. A [`Renderer`] drives one or more.
struct Lane {
    gpu: Gpu,
    pub pad: RowPadding,
    target: wgpu::Texture,
    target_view: wgpu::TextureView,
    /// One pipeline per [`Kind`], indexed by its number.
    shapes: Vec<wgpu::RenderPipeline>,
    text: wgpu::RenderPipeline,
    shapes_bind: wgpu::BindGroup,
    text_bind: wgpu::BindGroup,
    shape_buf: wgpu::Buffer,
    glyph_buf: wgpu::Buffer,
    slots: Vec<Slot>,
    next: usize,
    clear: wgpu::Color,
    /// The grid tile texture of the last [`Backdrop::Grid`], or `None` where the
    /// adapter cannot hold it (the grid is then drawn as lines).
    grid: Option<(GridTile, Option<wgpu::Texture>)>,
    /// The HUD's fixed layer: its texture (and view) and what was last drawn into it.
    hud_tex: Option<(wgpu::Texture, wgpu::TextureView)>,
    hud_drawn: Option<(Vec<ShapeInstance>, Vec<GlyphInstance>)>,
    glyph_scratch: Vec<GlyphInstance>,
    /// Frames handed out and not yet dropped, over all lanes, and how many the
    /// consumers may hold.
    alive: Arc<AtomicUsize>,
    budget: usize,
}

impl Slot {
    fn new(device: &wgpu::Device, pad: &RowPadding, i: usize) -> Slot {
        Slot {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&format!("readback {i}")),
                size: pad.buffer_size(),
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            }),
            pending: None,
            lease: None,
        }
    }

    /// Waits until the frame last read from this buffer is no longer in use, and
    /// unmaps it. Consumers may hold `budget` frames in all; when they hold more, or do
    /// not release one within [`RELEASE_TIMEOUT`], waiting would hang: an error instead.
    fn reclaim(&mut self, alive: &AtomicUsize, budget: usize) -> Result<()> {
        use mpsc::{RecvTimeoutError, TryRecvError};
        let Some(lease) = self.lease.take() else {
            return Ok(());
        };
        // Err(Disconnected) is the signal: the Readback was dropped.
        if let Err(TryRecvError::Empty) = lease.try_recv() {
            let held = alive.load(Ordering::Acquire);
            if held > budget {
                return Err(Error::Runtime(format!(
                    "the frame consumers hold {held} frames, more than the {budget} they declared; \
                     the renderer cannot reuse a staging buffer (a FrameSink must declare what it keeps)"
                )));
            }
            if let Err(RecvTimeoutError::Timeout) = lease.recv_timeout(RELEASE_TIMEOUT) {
                return Err(Error::Runtime(format!(
                    "a frame consumer kept a frame for more than {} s without releasing it",
                    RELEASE_TIMEOUT.as_secs()
                )));
            }
        }
        self.buffer.unmap();
        Ok(())
    }
}

fn instance_buffer(device: &wgpu::Device, label: &str, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(256),
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

impl Lane {
    /// A lane with the staging buffers its own pipeline needs; see [`Lane::add_slots`].
    fn new(
        width: u32,
        height: u32,
        style: &Style,
        atlas: &Atlas,
        alive: Arc<AtomicUsize>,
    ) -> Result<Lane> {
        let gpu = Gpu::new()?;
        let max = gpu.device.limits().max_texture_dimension_2d;
        if width > max || height > max {
            return Err(Error::Usage(format!(
                "{width}x{height} exceeds this adapter's texture limit of {max} px a side ({})",
                gpu.adapter_name()
            )));
        }
        let pad = RowPadding::new(width, height);
        let device = &gpu.device;

        let (shapes, text, shapes_bind, text_bind, target) = gpu.scoped("creating the pipelines", |device| {
            let target = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("frame"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            let globals = Globals {
                viewport: [width as f32, height as f32],
                _pad: [0.0; 2],
            };
            let globals_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("globals"),
                contents: bytemuck::bytes_of(&globals),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let atlas_tex = device.create_texture_with_data(
                &gpu.queue,
                &wgpu::TextureDescriptor {
                    label: Some("glyph atlas"),
                    size: wgpu::Extent3d {
                        width: atlas.width,
                        height: atlas.height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::R8Unorm,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                &atlas.data,
            );
            let atlas_view = atlas_tex.create_view(&wgpu::TextureViewDescriptor::default());

            let uniform_entry = wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            };
            let shapes_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("shapes"),
                entries: &[uniform_entry],
            });
            let text_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("text"),
                entries: &[
                    uniform_entry,
                    wgpu::BindGroupLayoutEntry {
                        binding: 1,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Float { filterable: false },
                            view_dimension: wgpu::TextureViewDimension::D2,
                            multisampled: false,
                        },
                        count: None,
                    },
                ],
            });
            let shapes_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("shapes"),
                layout: &shapes_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: globals_buf.as_entire_binding(),
                }],
            });
            let text_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("text"),
                layout: &text_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: globals_buf.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&atlas_view),
                    },
                ],
            });
            let shape_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4, 3 => Float32x4, 4 => Uint32];
            let glyph_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4];
            let shapes_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("shapes"),
                source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/shapes.wgsl").into()),
            });
            let text_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("text"),
                source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/text.wgsl").into()),
            });
            let pipeline = |label: &str,
                            module: &wgpu::ShaderModule,
                            (vs, fs): (&str, &str),
                            layout: &wgpu::BindGroupLayout,
                            stride: usize,
                            attrs: &[wgpu::VertexAttribute],
                            blend: bool| {
                let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(label),
                    bind_group_layouts: &[Some(layout)],
                    immediate_size: 0,
                });
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(label),
                    layout: Some(&pl),
                    vertex: wgpu::VertexState {
                        module,
                        entry_point: Some(vs),
                        compilation_options: Default::default(),
                        buffers: &[Some(wgpu::VertexBufferLayout {
                            array_stride: stride as wgpu::BufferAddress,
                            step_mode: wgpu::VertexStepMode::Instance,
                            attributes: attrs,
                        })],
                    },
                    primitive: wgpu::PrimitiveState {
                        topology: wgpu::PrimitiveTopology::TriangleStrip,
                        ..Default::default()
                    },
                    depth_stencil: None,
                    multisample: wgpu::MultisampleState::default(),
                    fragment: Some(wgpu::FragmentState {
                        module,
                        entry_point: Some(fs),
                        compilation_options: Default::default(),
                        targets: &[Some(wgpu::ColorTargetState {
                            format: FORMAT,
                            blend: blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            };
            let shapes: Vec<wgpu::RenderPipeline> = Kind::ALL
                .iter()
                .map(|k| {
                    pipeline(
                        &format!("shapes {k:?}"),
                        &shapes_module,
                        k.entry_points(),
                        &shapes_layout,
                        std::mem::size_of::<ShapeInstance>(),
                        &shape_attrs,
                        k.blends(),
                    )
                })
                .collect();
            let text = pipeline(
                "text",
                &text_module,
                ("vs_main", "fs_main"),
                &text_layout,
                std::mem::size_of::<GlyphInstance>(),
                &glyph_attrs,
                true,
            );
            (shapes, text, shapes_bind, text_bind, target)
        })?;
        let target_view = target.create_view(&wgpu::TextureViewDescriptor::default());
        let slots = (0..IN_FLIGHT).map(|i| Slot::new(device, &pad, i)).collect();
        let bg = style.background;
        // The clear colour is given in linear space for an sRGB target.
        let clear = wgpu::Color {
            r: bg[0] as f64,
            g: bg[1] as f64,
            b: bg[2] as f64,
            a: 1.0,
        };
        let shape_buf = instance_buffer(device, "shapes", 64 * 1024);
        let glyph_buf = instance_buffer(device, "glyphs", 16 * 1024);
        gpu.take_error()?;
        Ok(Lane {
            gpu,
            pad,
            target,
            target_view,
            shapes,
            text,
            shapes_bind,
            text_bind,
            shape_buf,
            glyph_buf,
            slots,
            next: 0,
            clear,
            grid: None,
            hud_tex: None,
            hud_drawn: None,
            glyph_scratch: Vec::new(),
            alive,
            budget: 0,
        })
    }

    /// "name (type, backend)" of the adapter in use.
    pub fn adapter_name(&self) -> String {
        self.gpu.adapter_name()
    }

    fn upload<T: bytemuck::Pod>(&mut self, which: u8, data: &[T]) {
        if data.is_empty() {
            return;
        }
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let buf = if which == 0 {
            &mut self.shape_buf
        } else {
            &mut self.glyph_buf
        };
        if (bytes.len() as u64) > buf.size() {
            let size = (bytes.len() as u64).next_power_of_two();
            *buf = instance_buffer(
                &self.gpu.device,
                if which == 0 { "shapes" } else { "glyphs" },
                size,
            );
        }
        self.gpu.queue.write_buffer(buf, 0, bytes);
    }

    /// Waits for the frame in slot `i`, if one is pending there, and returns it.
    fn collect(&mut self, i: usize) -> Result<Option<FramePixels>> {
        let Some(p) = self.slots[i].pending.take() else {
            return Ok(None);
        };
        self.gpu
            .device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(p.index),
                timeout: Some(std::time::Duration::from_secs(60)),
            })
            .map_err(|e| Error::Gpu(format!("waiting for frame {}: {e}", p.tag)))?;
        match p.mapped.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(Error::Gpu(format!("reading back frame {}: {e}", p.tag))),
            Err(_) => {
                return Err(Error::Gpu(format!(
                    "reading back frame {}: mapping never finished",
                    p.tag
                )))
            }
        }
        let slot = &mut self.slots[i];
        let view = match slot.buffer.slice(..).get_mapped_range() {
            Ok(v) => v,
            Err(e) => {
                slot.buffer.unmap();
                return Err(Error::Gpu(format!("reading back frame {}: {e}", p.tag)));
            }
        };
        let (tx, rx) = mpsc::channel();
        slot.lease = Some(rx);
        self.alive.fetch_add(1, Ordering::AcqRel);
        Ok(Some(FramePixels {
            k: p.tag as usize,
            pad: self.pad,
            pixels: Arc::new(Readback {
                view,
                _lease: tx,
                alive: self.alive.clone(),
            }),
        }))
    }

    /// The texture of a grid tile, or `None` where it exceeds the adapter's limit.
    fn grid_texture(&self, tile: &GridTile) -> Result<Option<wgpu::Texture>> {
        let (tw, th, pixels) = tile.texture(self.pad.width, self.pad.height);
        let max = self.gpu.device.limits().max_texture_dimension_2d;
        if tw > max || th > max {
            return Ok(None);
        }
        let texture = self.gpu.scoped("creating the grid texture", |device| {
            device.create_texture_with_data(
                &self.gpu.queue,
                &wgpu::TextureDescriptor {
                    label: Some("grid tile"),
                    size: wgpu::Extent3d {
                        width: tw,
                        height: th,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: FORMAT,
                    usage: wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                &pixels,
            )
        })?;
        Ok(Some(texture))
    }

    /// Records one render pass into `view`: `shapes` (already uploaded at the start of
    /// the shape buffer) back to front, one draw per run of a kind, then the glyphs
    /// `glyphs` of the glyph buffer.
    fn record_pass(
        &self,
        enc: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        load: wgpu::LoadOp<wgpu::Color>,
        shapes: &[ShapeInstance],
        glyphs: std::ops::Range<u32>,
    ) {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("frame"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if !shapes.is_empty() {
            pass.set_bind_group(0, &self.shapes_bind, &[]);
            pass.set_vertex_buffer(0, self.shape_buf.slice(..));
            let mut start = 0;
            while start < shapes.len() {
                let kind = shapes[start].kind;
                let mut end = start + 1;
                while end < shapes.len() && shapes[end].kind == kind {
                    end += 1;
                }
                let k = Kind::ALL[kind as usize];
                pass.set_pipeline(&self.shapes[kind as usize]);
                pass.draw(0..k.vertex_count(), start as u32..end as u32);
                start = end;
            }
        }
        if !glyphs.is_empty() {
            pass.set_pipeline(&self.text);
            pass.set_bind_group(0, &self.text_bind, &[]);
            pass.set_vertex_buffer(0, self.glyph_buf.slice(..));
            pass.draw(0..4, glyphs);
        }
    }

    /// Draws the HUD's fixed layer into its frame-sized texture (created on first use),
    /// as a submission of its own ahead of the frame's.
    fn draw_fixed_hud(&mut self, shapes: &[ShapeInstance], glyphs: &[GlyphInstance]) -> Result<()> {
        if self.hud_tex.is_none() {
            let texture = self.gpu.scoped("creating the HUD texture", |device| {
                device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("hud"),
                    size: wgpu::Extent3d {
                        width: self.pad.width,
                        height: self.pad.height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: FORMAT,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                    view_formats: &[],
                })
            })?;
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            self.hud_tex = Some((texture, view));
        }
        self.upload(0, shapes);
        self.upload(1, glyphs);
        let mut enc = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("hud") });
        if let Some((_, view)) = &self.hud_tex {
            let n = glyphs.len() as u32;
            self.record_pass(
                &mut enc,
                view,
                wgpu::LoadOp::Clear(self.clear),
                shapes,
                0..n,
            );
        }
        self.gpu.queue.submit([enc.finish()]);
        self.hud_drawn = Some((shapes.to_vec(), glyphs.to_vec()));
        self.gpu.take_error()
    }

    /// Draws `scene` as frame `tag`, and returns the frame submitted `GPU_DEPTH` frames
    /// earlier on this lane, if any. Before reusing a staging buffer it waits until the
    /// frame last handed out from it is dropped.
    pub fn submit(&mut self, scene: &Scene, tag: u64) -> Result<Option<FramePixels>> {
        let n = self.slots.len();
        let i = self.next;
        self.next = (self.next + 1) % n;
        // With more slots than GPU_DEPTH, the frame this buffer held was handed out
        // GPU_DEPTH submissions after it was drawn; wait until its consumer is done.
        if self.slots[i].pending.is_some() {
            return Err(Error::Gpu(format!(
                "frame {tag}: staging buffer {i} still holds an uncollected frame"
            )));
        }
        self.slots[i].reclaim(&self.alive, self.budget)?;
        let mut enc = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        // The backdrop: a window of the cached grid texture, copied (cheaper than a
        // clear on a software rasteriser), else a clear (and the grid as lines).
        let mut load = wgpu::LoadOp::Clear(self.clear);
        let mut grid_lines = Vec::new();
        if let Backdrop::Grid(tile) = scene.backdrop {
            let (w, h) = (self.pad.width, self.pad.height);
            if !self
                .grid
                .as_ref()
                .is_some_and(|(t, _)| t.same_texture(&tile))
            {
                self.grid = Some((tile, self.grid_texture(&tile)?));
            }
            match self.grid.as_ref().and_then(|(_, t)| t.as_ref()) {
                Some(texture) => {
                    let [ox, oy] = tile.offset();
                    enc.copy_texture_to_texture(
                        wgpu::TexelCopyTextureInfo {
                            texture,
                            mip_level: 0,
                            origin: wgpu::Origin3d { x: ox, y: oy, z: 0 },
                            aspect: wgpu::TextureAspect::All,
                        },
                        self.target.as_image_copy(),
                        wgpu::Extent3d {
                            width: w,
                            height: h,
                            depth_or_array_layers: 1,
                        },
                    );
                    load = wgpu::LoadOp::Load;
                }
                None => grid_lines = tile.lines(w, h),
            }
        }
        // Fallback grid lines go first, under everything.
        let shapes: std::borrow::Cow<[ShapeInstance]> = if grid_lines.is_empty() {
            std::borrow::Cow::Borrowed(&scene.shapes)
        } else {
            let mut all = grid_lines;
            all.extend_from_slice(&scene.shapes);
            std::borrow::Cow::Owned(all)
        };
        // The HUD's fixed layer, drawn again only when it changes (normally once).
        let hud = &scene.hud;
        if !hud.copies.is_empty()
            && self
                .hud_drawn
                .as_ref()
                .is_none_or(|(s, g)| *s != hud.fixed_shapes || *g != hud.fixed_glyphs)
        {
            self.draw_fixed_hud(&hud.fixed_shapes, &hud.fixed_glyphs)?;
        }
        let mut glyphs = std::mem::take(&mut self.glyph_scratch);
        glyphs.clear();
        glyphs.extend_from_slice(&scene.glyphs);
        glyphs.extend_from_slice(&hud.glyphs);
        self.upload(0, &shapes);
        self.upload(1, &glyphs);
        let n1 = scene.glyphs.len() as u32;
        self.record_pass(&mut enc, &self.target_view, load, &shapes, 0..n1);
        if let Some((fixed, _)) = &self.hud_tex {
            for &[x0, y0, x1, y1] in &hud.copies {
                let at = wgpu::Origin3d { x: x0, y: y0, z: 0 };
                enc.copy_texture_to_texture(
                    wgpu::TexelCopyTextureInfo {
                        texture: fixed,
                        mip_level: 0,
                        origin: at,
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::TexelCopyTextureInfo {
                        texture: &self.target,
                        mip_level: 0,
                        origin: at,
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::Extent3d {
                        width: x1 - x0,
                        height: y1 - y0,
                        depth_or_array_layers: 1,
                    },
                );
            }
        }
        if !hud.glyphs.is_empty() {
            let n = glyphs.len() as u32;
            self.record_pass(&mut enc, &self.target_view, wgpu::LoadOp::Load, &[], n1..n);
        }
        self.glyph_scratch = glyphs;
        let slot = &mut self.slots[i];
        enc.copy_texture_to_buffer(
            self.target.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &slot.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.pad.padded),
                    rows_per_image: Some(self.pad.height),
                },
            },
            wgpu::Extent3d {
                width: self.pad.width,
                height: self.pad.height,
                depth_or_array_layers: 1,
            },
        );
        let index = self.gpu.queue.submit([enc.finish()]);
        let (tx, rx) = mpsc::channel();
        slot.buffer
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |r| {
                let _ = tx.send(r);
            });
        slot.pending = Some(Pending {
            tag,
            index,
            mapped: rx,
        });
        self.gpu.take_error()?;
        // Hand out the frame submitted GPU_DEPTH frames ago, so that its consumer works
        // on it while later frames draw, and has the spare buffers' worth of slack.
        self.collect((i + n - GPU_DEPTH) % n)
    }

    /// Adds `n` staging buffers for consumers that may hold `budget` frames in all;
    /// only before the first frame, while the ring is empty.
    fn add_slots(&mut self, n: usize, budget: usize) {
        self.budget = budget;
        debug_assert!(self.slots.iter().all(|s| s.pending.is_none()) && self.next == 0);
        for _ in 0..n {
            let i = self.slots.len();
            self.slots.push(Slot::new(&self.gpu.device, &self.pad, i));
        }
    }

    /// The slot of the oldest frame still in flight, with its tag.
    fn oldest(&self) -> Option<(u64, usize)> {
        (0..self.slots.len())
            .filter_map(|i| self.slots[i].pending.as_ref().map(|p| (p.tag, i)))
            .min()
    }
}

/// Draws scenes into off-screen `Rgba8UnormSrgb` textures and hands back the pixels of
/// each frame, in order, with several frames in flight.
///
/// On a software adapter (lavapipe) it drives two devices and gives them alternate
/// frames: each device runs its copies and command setup on a single thread, so one
/// device leaves cores idle that a second one fills. Both run the same JIT-compiled
/// shaders, so the frames are the same as from one device.
pub struct Renderer {
    lanes: Vec<Lane>,
    next: usize,
    pub pad: RowPadding,
    /// The glyph atlas (each lane holds the same one on its device).
    pub atlas: Atlas,
}

/// How many devices draw frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Lanes {
    /// Two on a software Vulkan adapter, one otherwise.
    #[default]
    Auto,
    /// Exactly this many (1 or 2).
    Fixed(usize),
}

impl Renderer {
    /// A renderer for frames of `width` × `height` whose consumers hold no frame after
    /// taking it (they copy what they need).
    pub fn new(width: u32, height: u32, style: &Style) -> Result<Renderer> {
        Self::with_options(width, height, style, 0, Lanes::Auto)
    }

    /// A renderer whose consumers may keep up to `held` frames alive at once (the PNG
    /// writers' queue): it adds that many staging buffers beyond the few its own
    /// pipeline needs, so drawing does not wait for encoding, and reports an error
    /// rather than hang when consumers keep more.
    pub fn with_options(
        width: u32,
        height: u32,
        style: &Style,
        held: usize,
        lanes: Lanes,
    ) -> Result<Renderer> {
        let atlas = Atlas::new(&scene::font_sizes(height)).map_err(Error::Runtime)?;
        let alive = Arc::new(AtomicUsize::new(0));
        let first = Lane::new(width, height, style, &atlas, alive.clone())?;
        let software = first.gpu.info.device_type == wgpu::DeviceType::Cpu
            && first.gpu.info.backend != wgpu::Backend::Gl;
        let count = match lanes {
            Lanes::Fixed(n) => n.clamp(1, 2),
            Lanes::Auto if software => 2,
            Lanes::Auto => 1,
        };
        let pad = first.pad;
        let mut all = vec![first];
        for _ in 1..count {
            all.push(Lane::new(width, height, style, &atlas, alive.clone())?);
        }
        // The spare buffers are shared out: each lane holds every other frame.
        for lane in &mut all {
            lane.add_slots(held.div_ceil(count), held);
        }
        Ok(Renderer {
            lanes: all,
            next: 0,
            pad,
            atlas,
        })
    }

    /// "name (type, backend)" of the adapter in use.
    pub fn adapter_name(&self) -> String {
        self.lanes[0].adapter_name()
    }

    /// Draws `scene` as frame `k`. Returns the frames finished on the way (at most one),
    /// in the order they were submitted.
    pub fn submit(&mut self, scene: &Scene, k: usize) -> Result<Option<FramePixels>> {
        let i = self.next;
        self.next = (i + 1) % self.lanes.len();
        // Each lane hands out its own frames in order; with frames dealt round robin,
        // so do all of them together.
        self.lanes[i].submit(scene, k as u64)
    }

    /// Finishes every frame still in flight and returns them, in order.
    pub fn flush(&mut self) -> Result<Vec<FramePixels>> {
        let mut out = Vec::new();
        loop {
            let next = self
                .lanes
                .iter()
                .enumerate()
                .filter_map(|(l, lane)| lane.oldest().map(|(tag, slot)| (tag, l, slot)))
                .min();
            let Some((_, l, slot)) = next else { break };
            out.extend(self.lanes[l].collect(slot)?);
        }
        for lane in &self.lanes {
            lane.gpu.take_error()?;
        }
        Ok(out)
    }

    /// Renders one scene and returns its pixels as tight RGBA8 rows (for tests, goldens).
    pub fn render_rgba(&mut self, scene: &Scene) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        self.flush()?;
        let mut frames: Vec<FramePixels> = self.submit(scene, 0)?.into_iter().collect();
        frames.extend(self.flush()?);
        if let Some(f) = frames.last() {
            f.unpad_rgba(&mut out);
        }
        Ok(out)
    }
}
