//! A device's means to draw: the render pipelines (one per shape [`Kind`], one for
//! text), their bind groups, and the instance buffers ([`Painter`] uploads shapes and
//! glyphs and records them into render passes).

use std::ops::Range;

use wgpu::util::DeviceExt;

use super::gpu::Gpu;
use super::primitives::{Globals, GlyphInstance, Kind, ShapeGpu, ShapeInstance};
use super::text::Atlas;

/// The format of every render target: the frame, the HUD panels' texture, the grid tile.
pub(super) const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// A `width` × `height` texture in [`FORMAT`] to draw into (and copy out of, as `usage`
/// adds): the frame target, the HUD panels.
pub(super) fn draw_target(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | usage,
        view_formats: &[],
    })
}

/// One pipeline per shape [`Kind`] (indexed by its number) and the text pipeline, with
/// the bind groups they read: the viewport size and the glyph atlas.
struct Pipelines {
    shapes: Vec<wgpu::RenderPipeline>,
    text: wgpu::RenderPipeline,
    shapes_bind: wgpu::BindGroup,
    text_bind: wgpu::BindGroup,
}

/// The bind group layouts and groups of both pipelines.
struct Bindings {
    shapes_layout: wgpu::BindGroupLayout,
    text_layout: wgpu::BindGroupLayout,
    shapes: wgpu::BindGroup,
    text: wgpu::BindGroup,
}

impl Bindings {
    /// The globals (viewport `width` × `height`) for both, and the atlas for the text.
    fn new(gpu: &Gpu, width: u32, height: u32, atlas: &Atlas) -> Bindings {
        let device = &gpu.device;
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
        let shapes = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shapes"),
            layout: &shapes_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals_buf.as_entire_binding(),
            }],
        });
        let text = device.create_bind_group(&wgpu::BindGroupDescriptor {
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
        Bindings {
            shapes_layout,
            text_layout,
            shapes,
            text,
        }
    }
}

/// What one pipeline is made of.
struct PipelineSpec<'a> {
    label: &'a str,
    module: &'a wgpu::ShaderModule,
    /// Vertex and fragment entry points.
    entry_points: (&'a str, &'a str),
    layout: &'a wgpu::BindGroupLayout,
    /// One instance per strip: its size and its vertex attributes.
    stride: usize,
    attributes: &'a [wgpu::VertexAttribute],
    /// Alpha blending over the target, or overwrite.
    blend: bool,
}

fn pipeline(device: &wgpu::Device, spec: &PipelineSpec) -> wgpu::RenderPipeline {
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(spec.label),
        bind_group_layouts: &[Some(spec.layout)],
        immediate_size: 0,
    });
    let (vs, fs) = spec.entry_points;
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(&pl),
        vertex: wgpu::VertexState {
            module: spec.module,
            entry_point: Some(vs),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: spec.stride as wgpu::BufferAddress,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: spec.attributes,
            })],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            ..Default::default()
        },
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: spec.module,
            entry_point: Some(fs),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: FORMAT,
                blend: spec.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

impl Pipelines {
    /// Every pipeline, for targets `width` × `height`.
    fn new(gpu: &Gpu, width: u32, height: u32, atlas: &Atlas) -> Pipelines {
        let device = &gpu.device;
        let bind = Bindings::new(gpu, width, height, atlas);
        let shapes_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shapes"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/shapes.wgsl").into()),
        });
        let text_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("text"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/text.wgsl").into()),
        });
        let shapes = Kind::ALL
            .iter()
            .map(|k| {
                pipeline(
                    device,
                    &PipelineSpec {
                        label: &format!("shapes {k:?}"),
                        module: &shapes_module,
                        entry_points: k.entry_points(),
                        layout: &bind.shapes_layout,
                        stride: size_of::<ShapeGpu>(),
                        attributes: &ShapeGpu::ATTRIBUTES,
                        blend: k.blends(),
                    },
                )
            })
            .collect();
        let text = pipeline(
            device,
            &PipelineSpec {
                label: "text",
                module: &text_module,
                entry_points: ("vs_main", "fs_main"),
                layout: &bind.text_layout,
                stride: size_of::<GlyphInstance>(),
                attributes: &GlyphInstance::ATTRIBUTES,
                blend: true,
            },
        );
        Pipelines {
            shapes,
            text,
            shapes_bind: bind.shapes,
            text_bind: bind.text,
        }
    }
}

/// A vertex buffer of instances, grown (to the next power of two) when data outgrows it.
struct InstanceBuffer {
    label: &'static str,
    buffer: wgpu::Buffer,
}

impl InstanceBuffer {
    fn new(device: &wgpu::Device, label: &'static str, bytes: u64) -> InstanceBuffer {
        InstanceBuffer {
            label,
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes.max(256),
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
        }
    }

    /// Writes `data` at the start of the buffer (at the next submission).
    fn write<T: bytemuck::Pod>(&mut self, gpu: &Gpu, data: &[T]) {
        if data.is_empty() {
            return;
        }
        let bytes: &[u8] = bytemuck::cast_slice(data);
        if (bytes.len() as u64) > self.buffer.size() {
            let size = (bytes.len() as u64).next_power_of_two();
            *self = InstanceBuffer::new(&gpu.device, self.label, size);
        }
        gpu.queue.write_buffer(&self.buffer, 0, bytes);
    }
}

/// The pipelines and instance buffers of one device, and what was last uploaded.
pub(super) struct Painter {
    pipelines: Pipelines,
    shape_buf: InstanceBuffer,
    glyph_buf: InstanceBuffer,
    /// The shapes uploaded last, as runs of one kind: one draw each.
    runs: Vec<(Kind, Range<u32>)>,
    /// Scratch: what the shaders read of the shapes, and the glyphs, before upload.
    shape_data: Vec<ShapeGpu>,
    glyph_data: Vec<GlyphInstance>,
}

impl Painter {
    /// The pipelines for targets `width` × `height` (run inside an error scope: this is
    /// where shaders are compiled).
    pub(super) fn new(gpu: &Gpu, width: u32, height: u32, atlas: &Atlas) -> Painter {
        Painter {
            pipelines: Pipelines::new(gpu, width, height, atlas),
            shape_buf: InstanceBuffer::new(&gpu.device, "shapes", 64 * 1024),
            glyph_buf: InstanceBuffer::new(&gpu.device, "glyphs", 16 * 1024),
            runs: Vec::new(),
            shape_data: Vec::new(),
            glyph_data: Vec::new(),
        }
    }

    /// Uploads the shapes of `parts`, one after the other, as the shapes of the passes
    /// recorded next ([`Painter::draw_shapes`]). Only what the shaders read is uploaded;
    /// the kinds make the runs.
    pub(super) fn upload_shapes(&mut self, gpu: &Gpu, parts: &[&[ShapeInstance]]) {
        self.runs.clear();
        self.shape_data.clear();
        for s in parts.iter().flat_map(|p| p.iter()) {
            let i = self.shape_data.len() as u32;
            match self.runs.last_mut() {
                Some((kind, run)) if *kind == s.kind() => run.end = i + 1,
                _ => self.runs.push((s.kind(), i..i + 1)),
            }
            self.shape_data.push(ShapeGpu::from(s));
        }
        self.shape_buf.write(gpu, &self.shape_data);
    }

    /// Uploads the glyphs of `parts`, one after the other; [`Painter::draw_glyphs`] draws
    /// a range of them. Returns where each part starts, and the end.
    pub(super) fn upload_glyphs<const N: usize>(
        &mut self,
        gpu: &Gpu,
        parts: [&[GlyphInstance]; N],
    ) -> [Range<u32>; N] {
        self.glyph_data.clear();
        let ranges = parts.map(|p| {
            let start = self.glyph_data.len() as u32;
            self.glyph_data.extend_from_slice(p);
            start..self.glyph_data.len() as u32
        });
        self.glyph_buf.write(gpu, &self.glyph_data);
        ranges
    }

    /// Draws every uploaded shape, back to front, one draw per run of a kind.
    pub(super) fn draw_shapes(&self, pass: &mut wgpu::RenderPass) {
        if self.runs.is_empty() {
            return;
        }
        let p = &self.pipelines;
        pass.set_bind_group(0, &p.shapes_bind, &[]);
        pass.set_vertex_buffer(0, self.shape_buf.buffer.slice(..));
        for (kind, run) in &self.runs {
            pass.set_pipeline(&p.shapes[*kind as usize]);
            pass.draw(0..kind.vertex_count(), run.clone());
        }
    }

    /// Draws the uploaded glyphs `glyphs`.
    pub(super) fn draw_glyphs(&self, pass: &mut wgpu::RenderPass, glyphs: Range<u32>) {
        if glyphs.is_empty() {
            return;
        }
        let p = &self.pipelines;
        pass.set_pipeline(&p.text);
        pass.set_bind_group(0, &p.text_bind, &[]);
        pass.set_vertex_buffer(0, self.glyph_buf.buffer.slice(..));
        pass.draw(0..4, glyphs);
    }
}

/// Begins a render pass into `view`, starting from `load`.
pub(super) fn begin_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPass<'e> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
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
    })
}
