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

use super::key::Shard;
use super::out::Journal;
use super::spec::Sweep;
use super::table::Row;

/// What a sweep's progress display is told.
pub trait Progress {
    /// `total` runs in this shard, `done` of them already in the folder.
    fn begin(&mut self, total: u64, done: u64);
    /// Another row written; `failed` so far among the new rows.
    fn advance(&mut self, row: &Row);
    fn end(&mut self);
}

/// How the runs went.
#[derive(Debug)]
pub struct Executed {
    /// Runs meant for this shard.
    pub total: u64,
    /// Runs the folder held before.
    pub resumed: u64,
    /// Runs written now.
    pub written: u64,
    /// The signal that stopped the sweep, if one did.
    pub interrupted: Option<i32>,
}

/// Runs what `journal` does not hold yet of `shard`'s runs.
pub fn execute(
    sweep: &Sweep,
    shard: Option<Shard>,
    jobs: usize,
    journal: &mut Journal,
    done: &HashSet<(u32, u64)>,
    progress: &mut dyn Progress,
) -> Result<Executed> {
    let total = sweep.grid.runs(shard).count() as u64;
    let resumed = sweep.grid.runs(shard).filter(|k| done.contains(k)).count() as u64;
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
    let mut written = 0u64;
    let mut interrupted = None;
    let mut failure: Option<Error> = None;
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            let tx = tx.clone();
            let todo = &todo;
            scope.spawn(move || loop {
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
            });
        }
        drop(tx);
        // Rows wait here until every row before them is written.
        let mut waiting: BTreeMap<usize, Row> = BTreeMap::new();
        let mut next_seq = 0usize;
        let mut write = |row: &Row, journal: &mut Journal| -> Result<()> {
            journal.append(row)?;
            written += 1;
            progress.advance(row);
            Ok(())
        };
        loop {
            let msg = match rx.try_recv() {
                Ok(m) => Some(m),
                Err(_) => {
                    // Nothing waiting: hand what is written to the OS, then block.
                    if let Err(e) = journal.flush() {
                        failure.get_or_insert(e);
                    }
                    rx.recv().ok()
                }
            };
            let Some((seq, res)) = msg else { break };
            match res {
                Ok(row) => {
                    waiting.insert(seq, row);
                }
                Err(Error::Interrupted { signal, .. }) => {
                    interrupted = Some(signal);
                    continue;
                }
                Err(e) => {
                    failure.get_or_insert(e);
                    continue;
                }
            }
            while let Some(row) = waiting.remove(&next_seq) {
                if failure.is_none() {
                    if let Err(e) = write(&row, journal) {
                        failure = Some(e);
                    }
                }
                next_seq += 1;
            }
        }
        // After an interrupt, runs that finished behind one that was stopped: they are
        // complete, so they are kept (the journal is then out of order, which the
        // finishing pass sorts).
        for row in waiting.into_values() {
            if failure.is_none() {
                if let Err(e) = write(&row, journal) {
                    failure = Some(e);
                }
            }
        }
        if let Err(e) = journal.flush() {
            failure.get_or_insert(e);
        }
    });
    progress.end();
    if let Some(e) = failure {
        return Err(e);
    }
    if interrupted.is_none() && resumed + written < total {
        if let Err(Error::Interrupted { signal, .. }) = crate::interrupt::check() {
            interrupted = Some(signal);
        }
    }
    Ok(Executed {
        total,
        resumed,
        written,
        interrupted,
    })
}
