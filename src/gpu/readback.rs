//! The read-backs of the stepping (the guard's record and the diagnostics
//! partials of each submission, and the device clock's record) through a ring
//! of staging buffers made once and reused: a submission ends with a copy into
//! its own slot of the ring, each slot is mapped with `map_async` as soon as
//! its submission is queued, and the host waits once, after the last
//! submission of a call, for all of them (`GpuStepper::advance`). So the
//! read-back of one submission completes while the next runs, and a call of
//! many submissions blocks the host once.

use super::context::GpuContext;
use crate::state::SolverError;
use std::sync::mpsc;

fn err(what: &str, e: impl std::fmt::Display) -> SolverError {
    SolverError::Gpu(format!("{what}: {e}"))
}

/// Staging buffers (MAP_READ | COPY_DST) of one size, made as the ring needs
/// more of them and kept; all of them are remade when a larger size is asked
/// for (a new upload with more particles).
#[derive(Debug, Default)]
pub struct StagingRing {
    slots: Vec<wgpu::Buffer>,
    size: u64,
    /// Staging buffers made so far (the test of their reuse).
    pub made: u64,
}

/// Where a `map_async` callback reports.
type MapResult = mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>;

/// The mappings asked for after a call's submissions: slot index, bytes and
/// the receiver of its `map_async` callback.
pub struct Pending {
    maps: Vec<(usize, u64, MapResult)>,
}

impl StagingRing {
    /// Make every slot at least `size` bytes now (before a call's first
    /// submission: a later [`StagingRing::slot`] of a larger size would
    /// remake the slots that earlier submissions of the call copy into).
    pub fn reserve(&mut self, size: u64) {
        let size = size.next_multiple_of(4);
        if size > self.size {
            self.slots.clear();
            self.size = size.next_multiple_of(256);
        }
    }

    /// Whether the slots are at least `size` bytes (a [`StagingRing::reserve`]
    /// of it would keep them).
    pub fn fits(&self, size: u64) -> bool {
        size.next_multiple_of(4) <= self.size
    }

    /// Slot `k`, at least `size` bytes (a multiple of 4).
    pub fn slot(&mut self, ctx: &GpuContext, k: usize, size: u64) -> wgpu::Buffer {
        self.reserve(size);
        while self.slots.len() <= k {
            self.made += 1;
            self.slots
                .push(ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("read-back ring"),
                    size: self.size,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }));
        }
        self.slots[k].clone()
    }

    /// Ask for the first `len` bytes of slot `k` to be mapped (after the
    /// submission that copies into it has been queued); nothing waits yet.
    pub fn map(&self, pending: &mut Pending, k: usize, len: u64) -> Result<(), SolverError> {
        let st = self
            .slots
            .get(k)
            .ok_or_else(|| SolverError::Gpu(format!("no read-back slot {k}")))?;
        let len = len.next_multiple_of(4);
        let (tx, rx) = mpsc::channel();
        st.slice(..len).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        pending.maps.push((k, len, rx));
        Ok(())
    }

    /// Wait (once) for every mapping of `pending`, copy the bytes out and unmap:
    /// the slots' contents in the order they were asked for. Every slot is
    /// unmapped whatever happened (a slot left mapped could not be copied
    /// into again), then a lost device or an error in the work waited for is
    /// reported before what it did to the mappings.
    /// `upto`: the submission to wait for (its mappings' last), where later
    /// ones may still be running (`None`: all of them).
    pub fn wait(
        &self,
        ctx: &GpuContext,
        pending: Pending,
        upto: Option<wgpu::SubmissionIndex>,
    ) -> Result<Vec<Vec<u8>>, SolverError> {
        let polled = ctx.device.poll(match upto {
            Some(index) => wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            },
            None => wgpu::PollType::wait_indefinitely(),
        });
        let mut out = Vec::with_capacity(pending.maps.len());
        let mut failed = None;
        for (k, len, rx) in pending.maps {
            let st = &self.slots[k];
            // The wait above completed every mapping, but its callback may
            // still be about to run on another thread that polls the same
            // device (the tests share one context): a poll there can take the
            // callback off the queue before ours returns. So wait for it; a
            // callback dropped unrun (a destroyed buffer) ends with an error.
            match rx.recv() {
                Ok(Ok(())) => match st.slice(..len).get_mapped_range() {
                    Ok(view) => out.push(view.to_vec()),
                    Err(e) => {
                        failed.get_or_insert(err("reading a mapped buffer", e));
                    }
                },
                Ok(Err(e)) => {
                    failed.get_or_insert(err("mapping a read-back buffer", e));
                }
                Err(e) => {
                    failed.get_or_insert(err("mapping a read-back buffer", e));
                }
            }
            st.unmap();
        }
        ctx.check()?;
        polled.map_err(|e| err("waiting for the device", e))?;
        match failed {
            Some(e) => Err(e),
            None => Ok(out),
        }
    }
}

impl Pending {
    pub fn new() -> Pending {
        Pending { maps: Vec::new() }
    }
}

impl Default for Pending {
    fn default() -> Pending {
        Pending::new()
    }
}
