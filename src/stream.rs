//! One run of a simulation as a stream of samples: the [`FrameSchedule`]'s frames, and,
//! for whoever asks, the talk times. Every consumer (telemetry, the renderer and its
//! sinks, the plots' series, the `fit` camera's bounds) is an [`Observer`] of the one
//! stream, so a command runs the simulation once; each sample's [`Frame`] is built once
//! and shown to every observer that wants it.

use crate::error::{Error, Result};
use crate::frame::{Frame, FrameSchedule};
use crate::sim::{Sim, SimConfig, Summary};

/// A consumer of the samples of a run.
pub trait Observer {
    /// Whether frame k's snapshot is needed (default: every frame).
    fn wants_frame(&self, _k: usize) -> bool {
        true
    }
    /// Whether the samples at talk times are needed (default: no).
    fn wants_talks(&self) -> bool {
        false
    }
    /// Whether this observer reads [`Frame::edges`] (default: yes). When no observer
    /// of a stream does, its frames are built with no edges, which a swarm's frames
    /// are mostly made of.
    fn wants_edges(&self) -> bool {
        true
    }
    /// Frame k of the schedule. Frames come in order; several frames may show the same
    /// step when fps exceeds 1 / dt (then `frame.step` repeats).
    fn frame(&mut self, _k: usize, _frame: &Frame) -> Result<()> {
        Ok(())
    }
    /// The sample right after talk number `talk` (0 is the start, before any talk).
    fn talk(&mut self, _talk: u64, _frame: &Frame) -> Result<()> {
        Ok(())
    }
}

/// A run of `cfg`, sampled at `schedule`'s frames.
pub struct FrameStream {
    sim: Sim,
    schedule: FrameSchedule,
}

impl FrameStream {
    /// A stream over a new run of `cfg` (at step 0), sampled at `schedule`'s frames.
    pub fn new(cfg: &SimConfig, schedule: FrameSchedule) -> FrameStream {
        FrameStream {
            sim: Sim::new(cfg),
            schedule,
        }
    }

    /// As [`FrameStream::new`] with the simulation on its own pool of `threads`.
    pub fn with_threads(cfg: &SimConfig, schedule: FrameSchedule, threads: usize) -> FrameStream {
        FrameStream {
            sim: Sim::with_threads(cfg, threads),
            schedule,
        }
    }

    /// A state that stopped being finite ends the run with an error, never a summary.
    fn check(&self) -> Result<()> {
        match self.sim.failure() {
            Some(f) => Err(Error::Runtime(f.to_string())),
            None => Ok(()),
        }
    }

    /// Runs the whole simulation, showing each sample to the observers that want it, in
    /// the order given, and returns the summary. The first observer error stops the run.
    pub fn run(mut self, observers: &mut [&mut dyn Observer]) -> Result<Summary> {
        let talks = observers.iter().any(|o| o.wants_talks());
        let edges = observers.iter().any(|o| o.wants_edges());
        let talk_every = self.sim.talk_every();
        let mut k = 0;
        // The frame of the current step, built when someone first needs it.
        let mut built: Option<Frame> = None;
        loop {
            let step = self.sim.step_index();
            let frame = |built: &mut Option<Frame>, sim: &Sim| -> Frame {
                built
                    .take()
                    .filter(|f| f.step == step)
                    .unwrap_or_else(|| sim.frame_with_edges(edges))
            };
            if talks && step.is_multiple_of(talk_every) {
                let f = frame(&mut built, &self.sim);
                for o in observers.iter_mut().filter(|o| o.wants_talks()) {
                    o.talk(step / talk_every, &f)?;
                }
                built = Some(f);
            }
            while k < self.schedule.len() && self.schedule.step_of(k) == step {
                if observers.iter().any(|o| o.wants_frame(k)) {
                    let f = frame(&mut built, &self.sim);
                    for o in observers.iter_mut().filter(|o| o.wants_frame(k)) {
                        o.frame(k, &f)?;
                    }
                    built = Some(f);
                }
                k += 1;
            }
            // The next stop: the next frame's step, or the next talk when wanted.
            let next_frame = (k < self.schedule.len()).then(|| self.schedule.step_of(k));
            let next_talk = talks.then(|| (step / talk_every + 1) * talk_every);
            let next = match (next_frame, next_talk) {
                (Some(a), Some(b)) => a.min(b),
                (a, b) => match a.or(b) {
                    Some(s) => s,
                    None => break,
                },
            };
            if next > self.sim.steps() || self.sim.done() {
                break;
            }
            self.sim.run_to(next);
            self.check()?;
            crate::interrupt::check()?;
        }
        self.sim.run_to_end();
        self.check()?;
        Ok(self.sim.summary())
    }
}
