//! Frames to PNG on a worker thread: the producer (planner, simulator) sends
//! owned scenes through a bounded crossbeam channel; the worker renders, reads
//! back and encodes `DIR/frames/frame_000000.png`, … (each via a temporary
//! file and a rename). A full channel blocks the producer: back-pressure, not
//! unbounded memory.

use super::{Backend, Image, RenderError, RenderScene, Renderer};
use std::path::PathBuf;

enum Job {
    Frame(PathBuf, RenderScene),
}

/// The frame writer: a worker thread with its own renderer.
pub struct FrameWriter {
    tx: Option<crossbeam_channel::Sender<Job>>,
    worker: Option<std::thread::JoinHandle<Result<usize, RenderError>>>,
    /// Adapter used (logged by callers).
    pub adapter_info: String,
    /// Largest frame side the adapter renders, pixels (check sizes before simulating).
    pub max_side: u32,
}

impl FrameWriter {
    /// Starts the worker (opening the adapter there); `capacity` frames may wait.
    pub fn new(backend: Backend, capacity: usize) -> Result<Self, RenderError> {
        let (tx, rx) = crossbeam_channel::bounded::<Job>(capacity.max(1));
        let (itx, irx) = std::sync::mpsc::channel();
        let worker = std::thread::spawn(move || -> Result<usize, RenderError> {
            let r = match Renderer::new(backend) {
                Ok(r) => {
                    let _ = itx.send(Ok((r.adapter_info.clone(), r.max_side)));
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
                match r.render(&scene) {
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
            Ok(Ok((info, max_side))) => Ok(FrameWriter {
                tx: Some(tx),
                worker: Some(worker),
                adapter_info: info,
                max_side,
            }),
            Ok(Err(msg)) => {
                let _ = worker.join();
                Err(RenderError::Setup(msg))
            }
            Err(_) => Err(RenderError::Setup("the render thread died".into())),
        }
    }

    /// Queues a frame (blocks while the queue is full).
    pub fn submit(&self, path: PathBuf, scene: RenderScene) -> Result<(), RenderError> {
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
