//! Offscreen rendering with wgpu (no window, no surface): a list of
//! (mesh, pose, colour) items and a camera become an RGBA image, read back and
//! encoded as PNG. Knows nothing of physics or planners: callers hand it what
//! to draw ([`RenderScene`]).
//!
//! Frames: world space, z up, lengths in the scene's units. Lighting: one
//! directional key light with a 1024² shadow map (3×3 PCF), ambient fill,
//! flat per-face normals, a ground plane with a subtle grid. Optional 4× MSAA.

pub mod diff;
pub mod frames;
pub mod gltf;
pub mod golden;
pub mod grasp;

pub mod plots;
pub mod projection;
pub mod scene;
pub mod video;

pub use scene::{Backend, Camera, Image, Item, RenderError, RenderScene};

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    pos: [f32; 3],
    color: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    light_view_proj: [[f32; 4]; 4],
    light_dir: [f32; 4],
    params: [f32; 4],
    eye: [f32; 4],
}

const SHADOW_SIZE: u32 = 1024;
const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A headless renderer: one adapter and device, pipelines built once.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// Adapter description (name and backend), for logs.
    pub adapter_info: String,
    /// The backend in use.
    pub backend: wgpu::Backend,
    /// Largest frame side the device can render (its 2-D texture limit), pixels.
    pub max_side: u32,
    layout: wgpu::BindGroupLayout,
    shadow_layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    pipeline_msaa: wgpu::RenderPipeline,
    overlay: wgpu::RenderPipeline,
    overlay_msaa: wgpu::RenderPipeline,
    shadow_pipeline: wgpu::RenderPipeline,
    shadow_view: wgpu::TextureView,
    shadow_sampler: wgpu::Sampler,
}

use crate::geom::{dot, sub, unit};

/// Row-major 4×4 product.
use projection::{gpu, look_at, mm, ortho, perspective};

impl Renderer {
    /// Requests an adapter (Vulkan preferred, GL fallback for `Auto`) and builds
    /// the pipelines. No adapter: an error naming the packages to install.
    pub fn new(backend: Backend) -> Result<Self, RenderError> {
        let tries: Vec<wgpu::Backends> = match backend {
            Backend::Auto => vec![wgpu::Backends::VULKAN, wgpu::Backends::GL],
            Backend::Vulkan => vec![wgpu::Backends::VULKAN],
            Backend::Gl => vec![wgpu::Backends::GL],
        };
        let mut last = String::new();
        for b in tries {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
            desc.backends = b;
            let instance = wgpu::Instance::new(desc);
            let adapter =
                pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::None,
                    force_fallback_adapter: false,
                    compatible_surface: None,
                    apply_limit_buckets: false,
                }));
            match adapter {
                Ok(a) => return Self::with_adapter(a),
                Err(e) => last = e.to_string(),
            }
        }
        Err(RenderError::Setup(format!(
            "no graphics adapter ({last}); on Debian/Ubuntu install a software renderer: \
             apt-get install -y mesa-vulkan-drivers libvulkan1 (Vulkan/lavapipe) or libegl1 libgl1-mesa-dri (GL/llvmpipe)"
        )))
    }

    fn with_adapter(adapter: wgpu::Adapter) -> Result<Self, RenderError> {
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("grasplab"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| {
            RenderError::Setup(format!("cannot open the {:?} device: {e}", info.backend))
        })?;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
            ],
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&layout)],
            ..Default::default()
        });
        // The shadow pass binds only the uniforms: the shadow map is its depth target.
        let shadow_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let spl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow"),
            bind_group_layouts: &[Some(&shadow_layout)],
            ..Default::default()
        });
        let vbl = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 2 => Float32x4],
        };
        let make = |samples: u32, on_top: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("scene"),
                layout: Some(&pl),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(vbl.clone())],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: if on_top { None } else { Some(wgpu::Face::Back) },
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(!on_top),
                    depth_compare: Some(if on_top {
                        wgpu::CompareFunction::Always
                    } else {
                        wgpu::CompareFunction::Less
                    }),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: COLOR_FORMAT,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let pipeline = make(1, false);
        let pipeline_msaa = make(4, false);
        // Overlays (contacts, normals, cone edges) are drawn over the bodies.
        let overlay = make(1, true);
        let overlay_msaa = make(4, true);
        let shadow_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow"),
            layout: Some(&spl),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_shadow"),
                compilation_options: Default::default(),
                buffers: &[Some(vbl.clone())],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        let shadow_tex = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow map"),
            size: wgpu::Extent3d {
                width: SHADOW_SIZE,
                height: SHADOW_SIZE,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let shadow_view = shadow_tex.create_view(&Default::default());
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        Ok(Renderer {
            adapter_info: format!("{} ({:?}, {})", info.name, info.backend, info.driver),
            backend: info.backend,
            max_side: device.limits().max_texture_dimension_2d,
            device,
            queue,
            layout,
            shadow_layout,
            pipeline,
            pipeline_msaa,
            overlay,
            overlay_msaa,
            shadow_pipeline,
            shadow_view,
            shadow_sampler,
        })
    }

    /// Renders `scene` and reads the image back.
    pub fn render(&self, scene: &RenderScene) -> Result<Image, RenderError> {
        let cam = &scene.camera;
        let (w, h) = (cam.width.max(1), cam.height.max(1));
        if w > self.max_side || h > self.max_side {
            return Err(RenderError::Setup(format!(
                "a {w}×{h} frame exceeds the adapter's largest texture side ({} pixels)",
                self.max_side
            )));
        }
        // Vertices in world space, one face normal per triangle.
        let mut verts: Vec<Vertex> = Vec::new();
        let mut idx: Vec<u32> = Vec::new();
        let mut over_idx: Vec<u32> = Vec::new();
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for it in &scene.items {
            let m = &it.pose;
            let base = verts.len() as u32;
            let color = [
                it.color[0],
                it.color[1],
                it.color[2],
                if it.unlit { 2.0 } else { 1.0 },
            ];
            for v in &it.mesh.vertices {
                let p =
                    [0, 1, 2].map(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2] + m[r][3]);
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
                verts.push(Vertex {
                    pos: p.map(|x| x as f32),
                    color,
                });
            }
            let out = if it.unlit { &mut over_idx } else { &mut idx };
            for t in &it.mesh.triangles {
                out.extend(t.iter().map(|&i| base + i));
            }
        }
        if verts.is_empty() {
            lo = [-1.0; 3];
            hi = [1.0; 3];
        }
        let center = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
        let mut radius = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt() / 2.0;
        if let Some((z, color)) = scene.ground {
            // A ground quad three scene radii across under the scene.
            let r = 3.0 * radius.max(1.0);
            let q = [
                [center[0] - r, center[1] - r, z],
                [center[0] + r, center[1] - r, z],
                [center[0] + r, center[1] + r, z],
                [center[0] - r, center[1] + r, z],
            ];
            let base = verts.len() as u32;
            for c in q {
                verts.push(Vertex {
                    pos: c.map(|x| x as f32),
                    color: [color[0], color[1], color[2], 0.0],
                });
            }
            idx.extend([0, 1, 2, 0, 2, 3].map(|k| base + k));
            radius = radius.max(1.0);
        }
        // Camera.
        let view = look_at(cam.eye, cam.target, cam.up);
        let dist = dot(sub(center, cam.eye), sub(center, cam.eye)).sqrt();
        let near = (dist - 4.0 * radius).max(dist * 0.01).max(1e-3);
        let far = dist + 4.0 * radius;
        let proj = perspective(cam.fov_y_deg.to_radians(), w as f64 / h as f64, near, far);
        let view_proj = mm(&proj, &view);
        // Light: orthographic along light_dir, fitted to the scene's bounding sphere.
        let ld = unit(scene.light_dir);
        let leye = [0, 1, 2].map(|k| center[k] - ld[k] * 3.0 * radius);
        let lup = if ld[2].abs() > 0.9 {
            [0.0, 1.0, 0.0]
        } else {
            [0.0, 0.0, 1.0]
        };
        let lview = look_at(leye, center, lup);
        let lproj = ortho(radius * 1.05, 0.5 * radius, 5.0 * radius);
        let light_view_proj = mm(&lproj, &lview);
        let globals = Globals {
            view_proj: gpu(&view_proj),
            light_view_proj: gpu(&light_view_proj),
            light_dir: [ld[0] as f32, ld[1] as f32, ld[2] as f32, 0.0],
            params: [
                0.3,
                1.0 / SHADOW_SIZE as f32,
                scene.grid as f32,
                if scene.shadows { 1.0 } else { 0.0 },
            ],
            eye: [cam.eye[0] as f32, cam.eye[1] as f32, cam.eye[2] as f32, 1.0],
        };
        use wgpu::util::DeviceExt;
        let gbuf = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("globals"),
                contents: bytemuck::bytes_of(&globals),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        if verts.is_empty() {
            verts.push(Vertex {
                pos: [0.0; 3],
                color: [0.0; 4],
            });
        }
        let n = idx.len() as u32;
        let n_over = over_idx.len() as u32;
        idx.extend_from_slice(&over_idx);
        if idx.is_empty() {
            idx.extend([0, 0, 0]);
        }
        let ibuf = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("indices"),
                contents: bytemuck::cast_slice(&idx),
                usage: wgpu::BufferUsages::INDEX,
            });
        let vbuf = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("vertices"),
                contents: bytemuck::cast_slice(&verts),
                usage: wgpu::BufferUsages::VERTEX,
            });
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: gbuf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&self.shadow_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&self.shadow_sampler),
                },
            ],
        });
        let shadow_bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow globals"),
            layout: &self.shadow_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: gbuf.as_entire_binding(),
            }],
        });
        let samples = if scene.msaa { 4 } else { 1 };
        let tex = |label: &str, format, samples: u32, usage| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let color = tex(
            "color",
            COLOR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let color_view = color.create_view(&Default::default());
        let msaa_tex = (samples > 1).then(|| {
            tex(
                "msaa",
                COLOR_FORMAT,
                samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
        });
        let msaa_view = msaa_tex
            .as_ref()
            .map(|t| t.create_view(&Default::default()));
        let depth = tex(
            "depth",
            DEPTH_FORMAT,
            samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let depth_view = depth.create_view(&Default::default());
        let row = 4 * w;
        let padded = row.div_ceil(256) * 256;
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (padded * h) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.shadow_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            if scene.shadows {
                pass.set_pipeline(&self.shadow_pipeline);
                pass.set_bind_group(0, &shadow_bind, &[]);
                pass.set_vertex_buffer(0, vbuf.slice(..));
                pass.set_index_buffer(ibuf.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..n, 0, 0..1);
            }
        }
        {
            let bg = scene.background;
            let (view, resolve) = match &msaa_view {
                Some(v) => (v, Some(&color_view)),
                None => (&color_view, None),
            };
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: bg[0] as f64,
                            g: bg[1] as f64,
                            b: bg[2] as f64,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            pass.set_pipeline(if samples > 1 {
                &self.pipeline_msaa
            } else {
                &self.pipeline
            });
            pass.set_bind_group(0, &bind, &[]);
            pass.set_vertex_buffer(0, vbuf.slice(..));
            pass.set_index_buffer(ibuf.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..n, 0, 0..1);
            if n_over > 0 {
                pass.set_pipeline(if samples > 1 {
                    &self.overlay_msaa
                } else {
                    &self.overlay
                });
                pass.draw_indexed(n..n + n_over, 0, 0..1);
            }
        }
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &color,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        readback.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Gpu(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Gpu(e.to_string()))?
            .map_err(|e| RenderError::Gpu(e.to_string()))?;
        let data = readback
            .slice(..)
            .get_mapped_range()
            .map_err(|e| RenderError::Gpu(format!("{e:?}")))?;
        let mut rgba = Vec::with_capacity((row * h) as usize);
        for y in 0..h {
            let s = (y * padded) as usize;
            rgba.extend_from_slice(&data[s..s + row as usize]);
        }
        drop(data);
        readback.unmap();
        Ok(Image {
            width: w,
            height: h,
            rgba,
        })
    }
}
