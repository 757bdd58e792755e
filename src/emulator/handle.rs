//! A running in-process emulator: its handle, and the state the serving thread publishes to it
//! after every tick.

use super::status::{EmulatorReport, EmulatorStatus, TickRecord};
use crate::hardware::TimingReport;
use std::collections::VecDeque;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Ticks of history kept.
pub(super) const HISTORY: usize = 20_000;

/// What the serving thread and a handle share: the buttons, and the state after the latest tick.
pub(super) struct Shared {
    pub(super) stop: AtomicBool,
    pub(super) estop: AtomicBool,
    pub(super) release_estop: AtomicBool,
    pub(super) inner: Mutex<SharedInner>,
}

pub(super) struct SharedInner {
    pub(super) status: EmulatorStatus,
    pub(super) history: VecDeque<TickRecord>,
    pub(super) timing: TimingReport,
}

impl Shared {
    /// Nothing pressed, the state `status` and `timing`, no history yet.
    pub(super) fn new(status: EmulatorStatus, timing: TimingReport) -> Shared {
        Shared {
            stop: AtomicBool::new(false),
            estop: AtomicBool::new(false),
            release_estop: AtomicBool::new(false),
            inner: Mutex::new(SharedInner {
                status,
                history: VecDeque::new(),
                timing,
            }),
        }
    }
}

/// A running in-process emulator; stops when dropped.
pub struct EmulatorHandle {
    pub(super) addr: SocketAddr,
    pub(super) shared: Arc<Shared>,
    pub(super) thread: Option<std::thread::JoinHandle<EmulatorReport>>,
}

impl EmulatorHandle {
    /// The address it listens on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }
    /// State after the latest tick.
    pub fn status(&self) -> EmulatorStatus {
        self.shared
            .inner
            .lock()
            .expect("emulator state")
            .status
            .clone()
    }
    /// The last ticks (up to 20 000), oldest first.
    pub fn history(&self) -> Vec<TickRecord> {
        let g = self.shared.inner.lock().expect("emulator state");
        g.history.iter().copied().collect()
    }
    /// Cycle timing so far.
    pub fn timing(&self) -> TimingReport {
        self.shared
            .inner
            .lock()
            .expect("emulator state")
            .timing
            .clone()
    }
    /// Press the e-stop (takes effect at the next tick).
    pub fn press_estop(&self) {
        self.shared.estop.store(true, Ordering::SeqCst);
    }
    /// Release the e-stop; the latched fault stays until the host resets it.
    pub fn release_estop(&self) {
        self.shared.release_estop.store(true, Ordering::SeqCst);
    }
    /// Wait until `pred` holds for the status, at most `timeout`; returns the last status and
    /// whether it held.
    pub fn wait_for(
        &self,
        timeout: Duration,
        mut pred: impl FnMut(&EmulatorStatus) -> bool,
    ) -> (EmulatorStatus, bool) {
        let end = Instant::now() + timeout;
        loop {
            let s = self.status();
            if pred(&s) {
                return (s, true);
            }
            if Instant::now() >= end || self.is_finished() {
                return (s, false);
            }
            std::thread::sleep(Duration::from_micros(500));
        }
    }
    /// Whether the emulator's thread has ended (time limit, `once`, or stopped).
    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(|t| t.is_finished())
    }
    /// Stop and return the report.
    pub fn stop(mut self) -> EmulatorReport {
        self.shared.stop.store(true, Ordering::SeqCst);
        let t = self.thread.take().expect("thread present until stop");
        t.join().expect("emulator thread panicked")
    }
}

impl Drop for EmulatorHandle {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
