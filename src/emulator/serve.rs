//! Serving: the clock that ticks every `tick_period` (on this thread or a thread of its own),
//! the receiver thread that queues datagrams with their arrival time, and the publication of
//! every tick to a handle.

use super::config::EmulatorConfig;
use super::controller::Emulator;
use super::error::EmulatorError;
use super::handle::{EmulatorHandle, HISTORY, Shared};
use super::status::EmulatorReport;
use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender};
use std::time::{Duration, Instant};

/// A datagram as the receiver thread queues it: bytes, sender, arrival time.
type Arrival = (Vec<u8>, SocketAddr, Instant);

/// Block on the socket and queue what arrives until `done`.
fn receive_loop(sock: UdpSocket, done: &AtomicBool, tx: Sender<Arrival>) {
    let _ = sock.set_read_timeout(Some(Duration::from_millis(20)));
    let mut buf = [0u8; 2048];
    while !done.load(Ordering::SeqCst) {
        if let Ok((n, from)) = sock.recv_from(&mut buf)
            && tx.send((buf[..n].to_vec(), from, Instant::now())).is_err()
        {
            break;
        }
    }
}

impl Emulator {
    /// Start serving on a thread of its own.
    pub fn spawn(config: EmulatorConfig) -> Result<EmulatorHandle, EmulatorError> {
        let emu = Emulator::new(config)?;
        let addr = emu.addr;
        let shared = Arc::new(emu.shared());
        let s2 = shared.clone();
        let thread = std::thread::Builder::new()
            .name("controller-emulator".into())
            .spawn(move || emu.serve(&s2, None))
            .map_err(EmulatorError::Thread)?;
        Ok(EmulatorHandle {
            addr,
            shared,
            thread: Some(thread),
        })
    }

    /// Serve on this thread until the time limit, the end of the first session (`once`), or
    /// `stop`.
    pub fn run(self, stop: &AtomicBool) -> EmulatorReport {
        let shared = self.shared();
        self.serve(&shared, Some(stop))
    }

    /// The state shared with a handle.
    fn shared(&self) -> Shared {
        Shared::new(self.status(), self.timer.report())
    }

    fn serve(mut self, shared: &Shared, stop: Option<&AtomicBool>) -> EmulatorReport {
        let t0 = Instant::now();
        let limit = Duration::from_secs_f64(self.config.max_seconds);
        let stopped =
            || shared.stop.load(Ordering::SeqCst) || stop.is_some_and(|s| s.load(Ordering::SeqCst));
        // A receiver thread blocks on the socket and queues datagrams with their arrival time;
        // the clock thread sleeps to each deadline (socket timeouts have only jiffy resolution,
        // sleeps have the high-resolution timer's).
        let done = AtomicBool::new(false);
        let (tx, rx) = std::sync::mpsc::channel::<Arrival>();
        let receiver_socket = self.socket.try_clone();
        std::thread::scope(|scope| {
            if let Ok(sock) = receiver_socket {
                let done = &done;
                scope.spawn(move || receive_loop(sock, done, tx));
            }
            let mut next = t0 + self.period;
            let mut last_tick_start: Option<Instant> = None;
            let mut ticks = 0u64;
            while !stopped() && t0.elapsed() < limit && !(self.config.once && self.session_ended) {
                self.wait_until_due(&rx, next);
                let now = Instant::now();
                self.time_tick(now, &mut next, &mut last_tick_start);
                if shared.estop.swap(false, Ordering::SeqCst) {
                    self.press_estop();
                }
                if shared.release_estop.swap(false, Ordering::SeqCst) {
                    self.estop = false;
                }
                let feedback = self.step(now);
                ticks += 1;
                next += self.period;
                // Publish the tick before the host can see its feedback.
                self.publish(shared, ticks);
                if let Some((bytes, host)) = feedback {
                    self.inject(false, bytes, host, now);
                }
            }
            done.store(true, Ordering::SeqCst);
            let report = EmulatorReport {
                ticks,
                timing: self.timer.report(),
                status: self.status(),
            };
            let mut g = shared.inner.lock().expect("emulator state");
            g.timing = report.timing.clone();
            g.status = report.status.clone();
            report
        })
    }

    /// Until the tick at `next` is due: take what arrived, release what is due, sleep.
    fn wait_until_due(&mut self, rx: &Receiver<Arrival>, next: Instant) {
        loop {
            while let Ok((bytes, from, at)) = rx.try_recv() {
                self.inject(true, bytes, from, at);
            }
            let now = Instant::now();
            self.release_due(now);
            if now >= next {
                break;
            }
            let wake = self.next_release().map_or(next, |r| r.min(next));
            let wait = wake.saturating_duration_since(now);
            // Wake at least every 2 ms to pass on what arrived (a hello's answer).
            std::thread::sleep(wait.min(Duration::from_millis(2)));
        }
    }

    /// Record the period and the lateness of the tick starting `now` (scheduled at `next`).
    fn time_tick(
        &mut self,
        now: Instant,
        next: &mut Instant,
        last_tick_start: &mut Option<Instant>,
    ) {
        if let Some(prev) = *last_tick_start {
            self.timer.periods.push((now - prev).as_secs_f64());
        }
        self.timer
            .latencies
            .push(now.saturating_duration_since(*next).as_secs_f64());
        *last_tick_start = Some(now);
        if now > *next + self.period {
            // Missed a whole period: re-anchor rather than run ticks back to back.
            self.counts.overruns += 1;
            *next = now;
        }
    }

    /// Publish the state after tick number `ticks` (the timing every 16 ticks).
    fn publish(&self, shared: &Shared, ticks: u64) {
        let mut g = shared.inner.lock().expect("emulator state");
        g.status = self.status();
        if let Some(r) = self.last_record {
            if g.history.len() == HISTORY {
                g.history.pop_front();
            }
            g.history.push_back(r);
        }
        if ticks.is_multiple_of(16) {
            g.timing = self.timer.report();
        }
    }
}
