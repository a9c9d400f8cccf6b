//! A lane's ring of staging buffers: each frame is copied into one and mapped, and
//! handed out as [`FramePixels`], a lease on the mapped buffer that the renderer waits
//! for (or reports, when consumers hold more than they declared) before reusing it.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};

use super::readback::RowPadding;
use crate::error::{Error, Result};

/// Readback buffers in flight: while the CPU builds frame k, the GPU may still be
/// drawing k − 1 and copying k − 2. [`Ring::add_slots`] adds more for consumers that
/// hold on to frames (the PNG writers).
const IN_FLIGHT: usize = 3;
/// Frames still drawing when one is handed out: frame k − 2 comes out after frame k
/// is submitted.
const GPU_DEPTH: usize = IN_FLIGHT - 1;

/// How long the renderer waits for a sink to release a frame it holds before giving up
/// (a PNG writer takes milliseconds; only a stuck sink takes this long).
const RELEASE_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(60);

struct Slot {
    buffer: wgpu::Buffer,
    pending: Option<Pending>,
    /// Disconnects when the [`Readback`] handed out from this buffer is dropped.
    lease: Option<mpsc::Receiver<()>>,
}

struct Pending {
    tag: u64,
    index: wgpu::SubmissionIndex,
    mapped: mpsc::Receiver<std::result::Result<(), wgpu::BufferAsyncError>>,
}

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
/// say how many ([`FrameSink::frames_held`]; the frame painter reserves that many
/// buffers from its sinks' declarations), or the renderer reports
/// an error instead of waiting for a buffer that never comes back.
#[derive(Clone)]
pub struct FramePixels {
    /// Frame number.
    pub k: usize,
    /// The frame's size and row padding (how to read `rows`).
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
    pub(crate) fn unpad_rgba(&self, dst: &mut Vec<u8>) {
        self.pad.unpad_rgba(self.rows(), dst)
    }
}

impl AsRef<[u8]> for FramePixels {
    fn as_ref(&self) -> &[u8] {
        self.rows()
    }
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

/// The staging buffers of one lane, used in turn.
pub(super) struct Ring {
    pad: RowPadding,
    slots: Vec<Slot>,
    next: usize,
    /// Frames handed out and not yet dropped, over all lanes, and how many the
    /// consumers may hold.
    alive: Arc<AtomicUsize>,
    budget: usize,
}

impl Ring {
    /// The buffers the lane's own pipeline needs, for consumers that hold no frame.
    pub(super) fn new(device: &wgpu::Device, pad: RowPadding, alive: Arc<AtomicUsize>) -> Ring {
        Ring {
            pad,
            slots: (0..IN_FLIGHT).map(|i| Slot::new(device, &pad, i)).collect(),
            next: 0,
            alive,
            budget: 0,
        }
    }

    /// Grows the ring to the buffers its pipeline needs plus `n`, for consumers that may
    /// hold `budget` frames in all; it never shrinks. Only between runs, while none of
    /// its frames is in flight.
    pub(super) fn reserve(&mut self, device: &wgpu::Device, n: usize, budget: usize) -> Result<()> {
        if self.slots.iter().any(|s| s.pending.is_some()) {
            return Err(Error::Runtime(
                "the renderer's staging buffers can only grow between runs".into(),
            ));
        }
        self.budget = self.budget.max(budget);
        while self.slots.len() < IN_FLIGHT + n {
            let i = self.slots.len();
            self.slots.push(Slot::new(device, &self.pad, i));
        }
        Ok(())
    }

    /// The next staging buffer in turn, for frame `tag`, once the frame last handed out
    /// from it is dropped.
    pub(super) fn claim(&mut self, tag: u64) -> Result<usize> {
        let i = self.next;
        self.next = (self.next + 1) % self.slots.len();
        // With more slots than GPU_DEPTH, the frame this buffer held was handed out
        // GPU_DEPTH submissions after it was drawn; wait until its consumer is done.
        if self.slots[i].pending.is_some() {
            return Err(Error::Gpu(format!(
                "frame {tag}: staging buffer {i} still holds an uncollected frame"
            )));
        }
        self.slots[i].reclaim(&self.alive, self.budget)?;
        Ok(i)
    }

    /// Records the copy of `target` (the whole frame) into staging buffer `i`.
    pub(super) fn copy_in(&self, enc: &mut wgpu::CommandEncoder, target: &wgpu::Texture, i: usize) {
        enc.copy_texture_to_buffer(
            target.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.slots[i].buffer,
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
    }

    /// Maps staging buffer `i` once submission `index` (frame `tag`) is done.
    pub(super) fn submitted(&mut self, i: usize, tag: u64, index: wgpu::SubmissionIndex) {
        let slot = &mut self.slots[i];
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
    }

    /// The slot whose frame is due after slot `i` was submitted: the one submitted
    /// `GPU_DEPTH` frames earlier, so that its consumer works on it while later frames
    /// draw, with the spare buffers' worth of slack.
    pub(super) fn due_after(&self, i: usize) -> usize {
        let n = self.slots.len();
        (i + n - GPU_DEPTH) % n
    }

    /// Waits for the frame in slot `i`, if one is pending there, and returns it.
    pub(super) fn collect(
        &mut self,
        device: &wgpu::Device,
        i: usize,
    ) -> Result<Option<FramePixels>> {
        let Some(p) = self.slots[i].pending.take() else {
            return Ok(None);
        };
        device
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

    /// The slot of the oldest frame still in flight, with its tag.
    pub(super) fn oldest(&self) -> Option<(u64, usize)> {
        (0..self.slots.len())
            .filter_map(|i| self.slots[i].pending.as_ref().map(|p| (p.tag, i)))
            .min()
    }
}

/// A consumer of finished frames.
pub trait FrameSink {
    /// How many frames this sink may keep alive after [`FrameSink::accept`] returns
    /// (clones of [`FramePixels`] sent to worker threads, say). The renderer keeps that
    /// many staging buffers spare; holding more is reported as an error, never waited
    /// for. Default 0: the sink copies what it needs.
    fn frames_held(&self) -> usize {
        0
    }
    /// Takes frame `frame.k`; frames come in order.
    fn accept(&mut self, frame: &FramePixels) -> Result<()>;
}
