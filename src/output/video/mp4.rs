//! MP4 through an `ffmpeg` child process (raw RGB on stdin, H.264, yuv420p), watched: a
//! child that takes no input and reports no progress for the stall timeout
//! (`FORMATION_SIM_ENCODER_TIMEOUT`, see `crate::environment`) is killed,
//! and one that exits 0 must have reported every frame encoded (its `-progress`
//! output), or the video is refused.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, SendTimeoutError, Sender};

use crate::error::{Error, Result};

/// What the watchers of the child saw.
#[derive(Default)]
struct Progress {
    /// Frames ffmpeg reported encoded (`frame=N` on its progress output).
    frames: AtomicU64,
    /// `progress=end` seen.
    ended: AtomicBool,
    /// Last sign of life: input taken or progress reported.
    last: Mutex<Option<Instant>>,
}

impl Progress {
    fn alive(&self) {
        if let Ok(mut l) = self.last.lock() {
            *l = Some(Instant::now());
        }
    }
    fn idle_for(&self) -> Duration {
        self.last
            .lock()
            .ok()
            .and_then(|l| *l)
            .map(|t| t.elapsed())
            .unwrap_or_default()
    }
}

/// A running ffmpeg fed with frames in order.
pub(super) struct Mp4 {
    tx: Option<Sender<Vec<u8>>>,
    writer: Option<JoinHandle<std::io::Result<()>>>,
    child: Option<Child>,
    stderr: Option<Receiver<String>>,
    progress_reader: Option<JoinHandle<()>>,
    progress: Arc<Progress>,
    timeout: Duration,
}

impl Mp4 {
    /// Starts ffmpeg writing `tmp` from `width`×`height` RGB frames at `fps`; a child
    /// that stalls for `timeout` is stopped.
    pub fn start(tmp: &Path, width: u32, height: u32, fps: f64, timeout: Duration) -> Result<Mp4> {
        let mut cmd = Command::new("ffmpeg");
        // Its own process group: a terminal's Ctrl-C reaches only formation-sim, which
        // then stops the run cleanly (and ffmpeg with it) instead of seeing ffmpeg die.
        #[cfg(unix)]
        {
            use std::os::unix::process::CommandExt;
            cmd.process_group(0);
        }
        let mut child = cmd
            .args(["-hide_banner", "-loglevel", "error", "-nostats", "-y"])
            .args(["-progress", "pipe:1", "-f", "rawvideo", "-pix_fmt", "rgb24"])
            .args(["-s", &format!("{width}x{height}"), "-r", &format!("{fps}"), "-i", "-"])
            // yuv420p needs even sizes: pad odd ones by a pixel.
            .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "veryfast"])
            .args(["-crf", "20", "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4"])
            .arg(tmp)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| {
                if e.kind() == std::io::ErrorKind::NotFound {
                    Error::Video(
                        "ffmpeg not found: MP4 output needs it on PATH (Debian/Ubuntu: apt-get install -y ffmpeg), or use --video FILE.gif".into(),
                    )
                } else {
                    Error::Video(format!("cannot start ffmpeg: {e}"))
                }
            })?;
        let missing = |what: &str| Error::Video(format!("ffmpeg has no {what}"));
        let mut stdin: ChildStdin = child.stdin.take().ok_or_else(|| missing("stdin"))?;
        let stdout = child.stdout.take().ok_or_else(|| missing("stdout"))?;
        let mut err = child.stderr.take().ok_or_else(|| missing("stderr"))?;
        let progress = Arc::new(Progress::default());
        progress.alive();
        let (said_tx, stderr) = crossbeam_channel::bounded(1);
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = err.read_to_end(&mut bytes);
            let _ = said_tx.send(String::from_utf8_lossy(&bytes).into_owned());
        });
        let p = progress.clone();
        let progress_reader = std::thread::spawn(move || {
            for line in BufReader::new(stdout).split(b'\n').map_while(|l| l.ok()) {
                p.alive();
                let line = String::from_utf8_lossy(&line);
                if let Some(n) = line.trim().strip_prefix("frame=") {
                    if let Ok(n) = n.trim().parse() {
                        p.frames.store(n, Ordering::Release);
                    }
                } else if line.trim() == "progress=end" {
                    p.ended.store(true, Ordering::Release);
                }
            }
        });
        let (tx, rx): (Sender<Vec<u8>>, Receiver<Vec<u8>>) = crossbeam_channel::bounded(4);
        let p = progress.clone();
        let writer = std::thread::spawn(move || {
            for frame in rx {
                stdin.write_all(&frame)?;
                p.alive();
            }
            Ok(())
        });
        Ok(Mp4 {
            tx: Some(tx),
            writer: Some(writer),
            child: Some(child),
            stderr: Some(stderr),
            progress_reader: Some(progress_reader),
            progress,
            timeout,
        })
    }

    fn stalled(&self) -> bool {
        self.progress.idle_for() > self.timeout
    }

    /// A wait loop's iteration that took far longer than its poll interval means this
    /// process was suspended (Ctrl-Z, SIGSTOP): that time is not ffmpeg's fault.
    fn forgive_suspension(&self, last: &mut Instant) {
        if last.elapsed() > Duration::from_secs(1) {
            self.progress.alive();
        }
        *last = Instant::now();
    }

    /// Queues one frame; an error when ffmpeg stopped or has taken nothing for the
    /// stall timeout (it is then killed).
    pub fn push(&mut self, rgb: &[u8]) -> Result<()> {
        let Some(tx) = self.tx.as_ref() else {
            return Err(Error::Video("the video was already finished".into()));
        };
        let mut frame = rgb.to_vec();
        let mut last = Instant::now();
        loop {
            self.forgive_suspension(&mut last);
            match tx.send_timeout(frame, Duration::from_millis(200)) {
                Ok(()) => return Ok(()),
                Err(SendTimeoutError::Timeout(f)) if !self.stalled() => frame = f,
                Err(SendTimeoutError::Timeout(_)) => {
                    return Err(self.abort(&format!(
                        "ffmpeg took no input for {} s and was stopped",
                        self.timeout.as_secs_f64()
                    )))
                }
                Err(SendTimeoutError::Disconnected(_)) => {
                    return Err(self.abort("ffmpeg stopped taking frames"))
                }
            }
        }
    }

    /// Kills the child and says what happened, with its exit and the tail of what it
    /// said.
    fn abort(&mut self, what: &str) -> Error {
        self.tx.take();
        let status = self.child.take().map(|mut c| {
            let _ = c.kill();
            c.wait()
        });
        let said = self.said();
        let status = match status {
            Some(Ok(s)) => format!(" ({})", describe(s)),
            _ => String::new(),
        };
        Error::Video(format!("{what}{status}{said}"))
    }

    /// "; ffmpeg said: …" with the tail of its stderr, or nothing.
    fn said(&mut self) -> String {
        // Bounded: a grandchild of ffmpeg may keep the pipe open after ffmpeg is gone.
        let text = self
            .stderr
            .take()
            .and_then(|rx| rx.recv_timeout(Duration::from_secs(2)).ok())
            .unwrap_or_default();
        if text.trim().is_empty() {
            String::new()
        } else {
            format!("; ffmpeg said:\n{}", super::tail(&text, 1500))
        }
    }

    /// Closes the input, waits (watched) for ffmpeg to finish, and checks that it
    /// encoded every one of the `frames` frames it was given.
    pub fn finish(mut self, frames: usize) -> Result<()> {
        self.tx.take();
        // Time spent before this call (the renderer finishing) is not ffmpeg's.
        self.progress.alive();
        // The writer ends once its queue is drained, or fails when ffmpeg goes away.
        let mut last = Instant::now();
        if let Some(w) = self.writer.take() {
            while !w.is_finished() {
                self.forgive_suspension(&mut last);
                if self.stalled() {
                    return Err(self.abort(&format!(
                        "ffmpeg took no input for {} s and was stopped",
                        self.timeout.as_secs_f64()
                    )));
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            if let Ok(Err(e)) = w.join() {
                let why = format!("ffmpeg stopped taking frames ({e})");
                return Err(self.abort(&why));
            }
        }
        let status = loop {
            self.forgive_suspension(&mut last);
            let Some(child) = self.child.as_mut() else {
                return Err(Error::Video("ffmpeg already gone".into()));
            };
            match child.try_wait() {
                Ok(Some(s)) => break s,
                Ok(None) if self.stalled() => {
                    return Err(self.abort(&format!(
                        "ffmpeg did not finish and reported no progress for {} s; stopped it",
                        self.timeout.as_secs_f64()
                    )))
                }
                Ok(None) => std::thread::sleep(Duration::from_millis(20)),
                Err(e) => return Err(Error::Video(format!("waiting for ffmpeg: {e}"))),
            }
        };
        self.child = None;
        if let Some(r) = self.progress_reader.take() {
            let _ = r.join();
        }
        if !status.success() {
            let said = self.said();
            return Err(Error::Video(format!(
                "ffmpeg failed ({}){said}",
                describe(status)
            )));
        }
        let encoded = self.progress.frames.load(Ordering::Acquire);
        if encoded != frames as u64 || !self.progress.ended.load(Ordering::Acquire) {
            let said = self.said();
            return Err(Error::Video(format!(
                "ffmpeg exited successfully but reported {encoded} of {frames} frames encoded{}; the video is not trusted{said}",
                if self.progress.ended.load(Ordering::Acquire) { "" } else { " and never reported the end" }
            )));
        }
        Ok(())
    }
}

impl Drop for Mp4 {
    fn drop(&mut self) {
        self.tx.take();
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// "exit status 3", "killed by signal 9".
fn describe(s: ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = s.signal() {
            return format!("killed by signal {sig}");
        }
    }
    match s.code() {
        Some(c) => format!("exit status {c}"),
        None => s.to_string(),
    }
}
