//! Running a sweep's runs: `jobs` worker threads take runs in run-key order from one
//! lazy list and simulate them (one run per thread at a time, no telemetry, nothing
//! kept per step); the calling thread writes the rows to the journal in run-key order
//! as they finish and hands them to the operating system whenever no row is waiting,
//! so a killed sweep loses only the runs in flight and the few finished behind the
//! oldest of them. An interrupt stops the workers after their current run; every
//! finished row is written.

use std::collections::{BTreeMap, HashSet};
use std::sync::Mutex;

use crate::error::{Error, Result};

use super::journal::Journal;
use super::key::Shard;
use super::row::Row;
use super::spec::Sweep;

/// What a sweep's progress display is told.
pub(crate) trait Progress {
    /// `total` runs in this shard, `done` of them already in the folder.
    fn begin(&mut self, total: u64, done: u64);
    /// Another row written; `failed` so far among the new rows.
    fn advance(&mut self, row: &Row);
    fn end(&mut self);
}

/// How the runs went.
#[derive(Debug)]
pub(crate) struct Executed {
    /// Runs the folder held before.
    pub resumed: u64,
    /// Runs written now.
    pub written: u64,
    /// The signal that stopped the sweep, if one did.
    pub interrupted: Option<i32>,
}

/// Runs what `journal` does not hold yet of `shard`'s runs.
pub(crate) fn execute(
    sweep: &Sweep,
    shard: Option<Shard>,
    jobs: usize,
    journal: &mut Journal,
    done: &HashSet<(u32, u64)>,
    progress: &mut dyn Progress,
) -> Result<Executed> {
    let (total, resumed) = sweep.grid.runs(shard).fold((0u64, 0u64), |(t, d), k| {
        (t + 1, d + u64::from(done.contains(&k)))
    });
    progress.begin(total, resumed);
    let todo = Mutex::new(
        sweep
            .grid
            .runs(shard)
            .filter(|k| !done.contains(k))
            .enumerate(),
    );
    // Bounded: workers wait rather than pile finished rows up in memory.
    let (tx, rx) = crossbeam_channel::bounded::<(usize, Result<Row>)>(64 * jobs.max(1));
    let mut out = InOrder {
        journal,
        progress,
        waiting: BTreeMap::new(),
        next_seq: 0,
        written: 0,
        interrupted: None,
        failure: None,
    };
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            let (tx, todo) = (tx.clone(), &todo);
            scope.spawn(move || work(sweep, todo, &tx));
        }
        drop(tx);
        loop {
            let msg = match rx.try_recv() {
                Ok(m) => Some(m),
                Err(_) => {
                    // Nothing waiting: hand what is written to the OS, then block.
                    out.flush();
                    rx.recv().ok()
                }
            };
            let Some((seq, res)) = msg else { break };
            out.receive(seq, res);
        }
        out.write_the_rest();
    });
    out.progress.end();
    if let Some(e) = out.failure {
        return Err(e);
    }
    let mut interrupted = out.interrupted;
    if interrupted.is_none() && resumed + out.written < total {
        if let Err(Error::Interrupted { signal, .. }) = crate::interrupt::check() {
            interrupted = Some(signal);
        }
    }
    Ok(Executed {
        resumed,
        written: out.written,
        interrupted,
    })
}

/// One worker: takes the next run, simulates it, sends its row (numbered), until the
/// list is empty, an interrupt comes, a run fails or the writer is gone.
fn work<I: Iterator<Item = (usize, (u32, u64))>>(
    sweep: &Sweep,
    todo: &Mutex<I>,
    tx: &crossbeam_channel::Sender<(usize, Result<Row>)>,
) {
    loop {
        if crate::interrupt::check().is_err() {
            break;
        }
        let next = match todo.lock() {
            Ok(mut it) => it.next(),
            Err(_) => None,
        };
        let Some((seq, (p, r))) = next else { break };
        let res = super::run::run(sweep, &sweep.points[p as usize], r);
        let stop = res.is_err();
        if tx.send((seq, res)).is_err() || stop {
            break;
        }
    }
}

/// The writing side: rows wait until every row before them is written, then go to the
/// journal in run-key order; the first failure stops the writing and is kept.
struct InOrder<'a> {
    journal: &'a mut Journal,
    progress: &'a mut dyn Progress,
    waiting: BTreeMap<usize, Row>,
    next_seq: usize,
    written: u64,
    interrupted: Option<i32>,
    failure: Option<Error>,
}

impl InOrder<'_> {
    /// Run `seq`'s result: a row to write in turn, an interrupt, or a failure.
    fn receive(&mut self, seq: usize, res: Result<Row>) {
        match res {
            Ok(row) => {
                self.waiting.insert(seq, row);
            }
            Err(Error::Interrupted { signal, .. }) => {
                self.interrupted = Some(signal);
                return;
            }
            Err(e) => {
                self.failure.get_or_insert(e);
                return;
            }
        }
        while let Some(row) = self.waiting.remove(&self.next_seq) {
            self.write(&row);
            self.next_seq += 1;
        }
    }

    /// After an interrupt, the runs that finished behind one that was stopped: they are
    /// complete, so they are kept (the journal is then out of order, which the
    /// finishing pass sorts). Then everything goes to the OS.
    fn write_the_rest(&mut self) {
        for row in std::mem::take(&mut self.waiting).into_values() {
            self.write(&row);
        }
        self.flush();
    }

    fn write(&mut self, row: &Row) {
        if self.failure.is_some() {
            return;
        }
        match self.journal.append(row) {
            Ok(()) => {
                self.written += 1;
                self.progress.advance(row);
            }
            Err(e) => self.failure = Some(e),
        }
    }

    fn flush(&mut self) {
        if let Err(e) = self.journal.flush() {
            self.failure.get_or_insert(e);
        }
    }
}
