//! The student's worker as the viewer sees it: spawned with its job, asked for frames,
//! waited for within the limits, and ended (or killed) with its device.

use std::io::Write as _;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use super::protocol::{AskedSize, Job, Reply, read_replies};
use super::{ENDING, STARTUP};

/// The worker process (its input kept piped), and its answers as they arrive.
pub(super) struct Worker {
    pub(super) child: Child,
    pub(super) replies: mpsc::Receiver<Reply>,
    pub(super) asked: AskedSize,
}

impl Worker {
    /// Starts a worker for `job` and waits for its device.
    pub(super) fn spawn(job: &Job) -> Result<Worker, String> {
        let exe = std::env::current_exe()
            .map_err(|e| format!("cannot find the gouraud-view binary: {e}"))?;
        let mut child = Command::new(exe)
            .arg("--student-worker")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| format!("cannot start the student's worker process: {e}"))?;
        let stdout = child.stdout.take().expect("piped");
        let (send, replies) = mpsc::channel();
        let asked = AskedSize::default();
        let reader_asked = asked.clone();
        std::thread::spawn(move || read_replies(stdout, reader_asked, send));
        let mut worker = Worker {
            child,
            replies,
            asked,
        };
        let line = serde_json::to_string(job).map_err(|e| e.to_string())?;
        worker
            .send(&line)
            .map_err(|_| "cannot hand the student's worker process its job".to_string())?;
        match worker.replies.recv_timeout(STARTUP) {
            Ok(Reply::Ready) => Ok(worker),
            Ok(Reply::Refused(m) | Reply::Failed(m)) => Err(m),
            Ok(Reply::Picture(_) | Reply::Prepared) => {
                Err("the worker process answered out of turn".to_string())
            }
            Err(mpsc::RecvTimeoutError::Timeout) => Err(format!(
                "the student's worker process did not start in {} s",
                STARTUP.as_secs()
            )),
            Err(mpsc::RecvTimeoutError::Disconnected) => Err(format!(
                "the student's worker process could not start ({})",
                worker
                    .end()
                    .map_or_else(|| "killed".to_string(), |s| s.to_string())
            )),
        }
    }

    pub(super) fn send(&mut self, line: &str) -> std::io::Result<()> {
        let stdin = self
            .child
            .stdin
            .as_mut()
            .ok_or_else(|| std::io::Error::other("closed"))?;
        writeln!(stdin, "{line}")?;
        stdin.flush()
    }

    /// Closes its input (its sign to end), waits for it within `ENDING` (killed after, as it
    /// is dropped), and says how it ended (None: killed).
    pub(super) fn end(mut self) -> Option<std::process::ExitStatus> {
        drop(self.child.stdin.take());
        let until = Instant::now() + ENDING;
        while Instant::now() < until {
            match self.child.try_wait() {
                Ok(Some(status)) => return Some(status),
                Ok(None) => std::thread::sleep(Duration::from_millis(10)),
                Err(_) => break,
            }
        }
        None
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // A worker not ended by `end` (a timeout, a reload), or past its wait, is stopped: it
        // may be drawing (kill is a no-op on one already waited for).
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
