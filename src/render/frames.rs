//! Frames to PNG on a worker thread: the producer (planner, simulator) sends
//! owned scenes through a bounded crossbeam channel; the worker renders, reads
//! back and encodes `DIR/frames/frame_000000.png`, … (each via a temporary
//! file and a rename). A full channel blocks the producer: back-pressure, not
//! unbounded memory.

use super::{Backend, Camera, Image, Item, RenderError, RenderScene, Renderer};
use crate::model::kinematics::Mat4;
use crate::model::TriMesh;
use std::path::PathBuf;
use std::sync::Arc;

/// An owned item (meshes shared).
#[derive(Debug, Clone)]
pub struct OwnedItem {
    /// Mesh in its own frame.
    pub mesh: Arc<TriMesh>,
    /// World pose.
    pub pose: Mat4,
    /// Colour.
    pub color: [f32; 3],
    /// Unlit overlay.
    pub unlit: bool,
}

/// An owned scene to render (what crosses the channel).
#[derive(Debug, Clone)]
pub struct OwnedScene {
    /// Items.
    pub items: Vec<OwnedItem>,
    /// Camera.
    pub camera: Camera,
    /// Key light direction.
    pub light_dir: [f64; 3],
    /// Ground height and colour.
    pub ground: Option<(f64, [f32; 3])>,
    /// Grid spacing.
    pub grid: f64,
    /// Background colour.
    pub background: [f32; 3],
    /// Shadows.
    pub shadows: bool,
    /// 4× MSAA.
    pub msaa: bool,
}

impl OwnedScene {
    /// A borrowed view for [`Renderer::render`].
    pub fn view(&self) -> RenderScene<'_> {
        RenderScene {
            items: self
                .items
                .iter()
                .map(|i| Item {
                    mesh: &i.mesh,
                    pose: i.pose,
                    color: i.color,
                    unlit: i.unlit,
                })
                .collect(),
            camera: self.camera,
            light_dir: self.light_dir,
            ground: self.ground,
            grid: self.grid,
            background: self.background,
            shadows: self.shadows,
            msaa: self.msaa,
        }
    }
}

enum Job {
    Frame(PathBuf, OwnedScene),
}

/// The frame writer: a worker thread with its own renderer.
pub struct FrameWriter {
    tx: Option<crossbeam_channel::Sender<Job>>,
    worker: Option<std::thread::JoinHandle<Result<usize, RenderError>>>,
    /// Adapter used (logged by callers).
    pub adapter_info: String,
}

impl FrameWriter {
    /// Starts the worker (opening the adapter there); `capacity` frames may wait.
    pub fn new(backend: Backend, capacity: usize) -> Result<Self, RenderError> {
        let (tx, rx) = crossbeam_channel::bounded::<Job>(capacity.max(1));
        let (itx, irx) = std::sync::mpsc::channel();
        let worker = std::thread::spawn(move || -> Result<usize, RenderError> {
            let r = match Renderer::new(backend) {
                Ok(r) => {
                    let _ = itx.send(Ok(r.adapter_info.clone()));
                    r
                }
                Err(e) => {
                    let _ = itx.send(Err(e.to_string()));
                    return Err(e);
                }
            };
            // PNG encoding and the atomic write run on a third thread, so
            // the renderer starts the next frame meanwhile.
            let (etx, erx) = crossbeam_channel::bounded::<(PathBuf, Image)>(2);
            let encoder = std::thread::spawn(move || -> Result<usize, RenderError> {
                let mut n = 0;
                for (path, img) in erx {
                    img.save(&path)?;
                    n += 1;
                }
                Ok(n)
            });
            let mut failed = None;
            for Job::Frame(path, scene) in rx {
                match r.render(&scene.view()) {
                    Ok(img) => {
                        if etx.send((path, img)).is_err() {
                            break; // the encoder stopped: its error is reported below
                        }
                    }
                    Err(e) => {
                        failed = Some(e);
                        break;
                    }
                }
            }
            drop(etx);
            let written = match encoder.join() {
                Ok(r) => r?,
                Err(_) => return Err(RenderError::Gpu("the PNG thread panicked".into())),
            };
            match failed {
                Some(e) => Err(e),
                None => Ok(written),
            }
        });
        match irx.recv() {
            Ok(Ok(info)) => Ok(FrameWriter {
                tx: Some(tx),
                worker: Some(worker),
                adapter_info: info,
            }),
            Ok(Err(msg)) => {
                let _ = worker.join();
                Err(RenderError::Setup(msg))
            }
            Err(_) => Err(RenderError::Setup("the render thread died".into())),
        }
    }

    /// Queues a frame (blocks while the queue is full).
    pub fn submit(&self, path: PathBuf, scene: OwnedScene) -> Result<(), RenderError> {
        self.tx
            .as_ref()
            .expect("open")
            .send(Job::Frame(path, scene))
            .map_err(|_| RenderError::Gpu("the render thread stopped".into()))
    }

    /// Waits for every queued frame; returns how many were written.
    pub fn finish(mut self) -> Result<usize, RenderError> {
        drop(self.tx.take());
        match self.worker.take().map(|w| w.join()) {
            Some(Ok(r)) => r,
            _ => Err(RenderError::Gpu("the render thread panicked".into())),
        }
    }
}
