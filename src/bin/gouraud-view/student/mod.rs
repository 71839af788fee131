//! The student's shader beside the lecture's (`--shader STUDENT.vert [--frag STUDENT.frag]`):
//! the files read and compiled here with `gouraud::student` (errors at the student's
//! `FILE:LINE:COL`), reloaded when they change on disk, and each frame drawn by a worker
//! process (this binary, `--student-worker`) that the viewer stops when a frame takes longer
//! than `--shader-timeout`.
//!
//! Why a process: a shader that loops forever keeps its queue busy for good, and a device
//! whose queue never idles can be neither waited for nor destroyed; in a process of its own
//! it takes only that process with it, while the window's device never runs the student's
//! code. The worker keeps its device and the prepared scene from frame to frame, so a frame
//! costs a draw and a picture through a pipe.

//!
//! `protocol`: the lines and pictures the two processes exchange; `process`: the worker as
//! the viewer sees it (spawned, asked, ended); `worker`: the worker's own side; `labels`: what
//! the UI paints over the panes.

mod labels;
mod process;
mod protocol;
mod worker;

pub use labels::PaneLabels;
pub use worker::worker;

use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::Duration;

use gouraud::lang::Texts;
use gouraud::render::RgbImage;
use gouraud::scene::Scene;
use gouraud::student::{ShaderSource, StudentShader};

use crate::source::Watch;
use crate::{Args, Failure};
use process::Worker;
use protocol::{Job, Reply, Request, packed};

/// How long the worker may take to start (its device): far above the usual second, bounded
/// so that a worker that never starts cannot hold the viewer.
const STARTUP: Duration = Duration::from_secs(60);
/// How long the worker may take to prepare a frame's scene (parse, meshes, upload, the
/// pipeline's compile) before its draw: not the shader's running time, so not
/// `--shader-timeout`'s; far above a big mesh's seconds under validation.
const PREPARATION: Duration = Duration::from_secs(120);
/// How long the worker may take to end once told to (its device's teardown).
const ENDING: Duration = Duration::from_secs(20);

/// The student's pane: the shader's files, what they compiled to, the worker, the last
/// picture and what the panel says of it.
pub struct StudentPane {
    vertex_path: PathBuf,
    fragment_path: Option<PathBuf>,
    watch: Watch,
    timeout: Duration,
    validate: bool,
    device: Option<String>,
    /// The files as they compiled (None: refused; `status` says why).
    job: Option<Job>,
    worker: Option<Worker>,
    /// A frame took too long: no new worker until the files change.
    stopped: bool,
    /// How many times the viewer reloaded its scene (its files, meshes included).
    loaded: u64,
    /// The last frame asked for (the scene's text and `loaded`), and its picture (None: no
    /// picture; `status` says why).
    last_request: Option<(String, u64)>,
    picture: Option<RgbImage>,
    /// What the panel and the pane say: empty while the picture is the shader's.
    status: Vec<String>,
    /// A failure of the machine seen on the way (the exit status is then 1).
    machine_failure: Option<String>,
}

impl StudentPane {
    /// The pane of `--shader` (None without it) and `--frag`, drawn within
    /// `--shader-timeout`, on `--device`, validated with `--validate`.
    pub fn new(args: &Args) -> Option<StudentPane> {
        let vertex_path = args.shader.clone()?;
        let fragment_path = args.frag.clone();
        let watch = Watch::files(
            std::iter::once(vertex_path.clone())
                .chain(fragment_path.clone())
                .collect(),
        );
        let mut pane = StudentPane {
            vertex_path,
            fragment_path,
            watch,
            timeout: Duration::from_secs_f64(args.shader_timeout),
            validate: args.validate,
            device: args.device.clone(),
            job: None,
            worker: None,
            stopped: false,
            loaded: 0,
            last_request: None,
            picture: None,
            status: Vec::new(),
            machine_failure: None,
        };
        pane.load(false);
        Some(pane)
    }

    /// The shader's vertex file, as messages name it.
    pub fn name(&self) -> String {
        self.vertex_path.display().to_string()
    }

    /// What the panel says: the reasons there is no picture, or that there is one.
    pub fn status_lines(&self, texts: &Texts) -> Vec<String> {
        if self.status.is_empty() {
            let mut line = texts.get("view-student-drawing", &[("file", self.name())]);
            if let Some(f) = &self.fragment_path {
                line.push_str(&format!(" (with {})", f.display()));
            }
            vec![line]
        } else {
            self.status.clone()
        }
    }

    /// Whether the pane has a picture (without one, its status says why).
    pub fn has_picture(&self) -> bool {
        self.picture.is_some()
    }

    /// The viewer reloaded its scene: the next frame is prepared anew (a mesh file may have
    /// changed under the same scene text).
    pub fn scene_reloaded(&mut self) {
        self.loaded += 1;
    }

    /// Reads and compiles the files again when one changed on disk; true when it did.
    pub fn poll(&mut self) -> bool {
        if !self.watch.changed() {
            return false;
        }
        self.load(true);
        true
    }

    /// Reads and compiles the files (a new worker is started for the next frame).
    fn load(&mut self, again: bool) {
        // The old worker is idle (frames are waited for): ended, not killed, so that its
        // validation check counts.
        self.end_worker();
        self.stopped = false;
        self.last_request = None;
        self.picture = None;
        let compiled = self.read().and_then(|(vertex, fragment)| {
            // naga is not expected to panic, but a student's file is exactly the input that
            // finds such a bug: that is a message in the panel, not the viewer's end.
            let shader = std::panic::catch_unwind(AssertUnwindSafe(|| {
                StudentShader::new(vertex.clone(), fragment.clone())
            }))
            .map_err(|_| {
                format!(
                    "{}: the shader compiler (naga) failed on this file; please report it",
                    vertex.name
                )
            })?
            .map_err(|e| e.to_string())?;
            for note in &shader.interface().notes {
                eprintln!("gouraud-view: note: {note}");
            }
            Ok(Job {
                vertex: (vertex.name, vertex.text),
                fragment: fragment.map(|f| (f.name, f.text)),
                validate: self.validate,
                device: self.device.clone(),
            })
        });
        self.set_status(compiled.as_ref().err().map_or("", String::as_str));
        self.job = compiled.ok();
        if self.job.is_some() {
            eprintln!(
                "gouraud-view: {} the student's shader {}",
                if again { "reloaded" } else { "loaded" },
                self.name()
            );
        }
    }

    /// Ends the worker, if there is one: anything but success (its validation check, its
    /// teardown) is a failure of the machine.
    fn end_worker(&mut self) {
        let Some(worker) = self.worker.take() else {
            return;
        };
        let why = match worker.end() {
            Some(s) if s.success() => return,
            Some(s) => s.to_string(),
            None => format!(
                "it did not end within {} s and was killed",
                ENDING.as_secs()
            ),
        };
        self.machine_failure
            .get_or_insert(format!("the student's worker process failed ({why})"));
    }

    /// The library's reader (`gouraud check`'s): a folder, more than 1 MiB or text that is
    /// not UTF-8 is refused by name.
    fn read(&self) -> Result<(ShaderSource, Option<ShaderSource>), String> {
        let read = |path: &Path| ShaderSource::read(path).map_err(|e| e.to_string());
        let vertex = read(&self.vertex_path)?;
        let fragment = self.fragment_path.as_deref().map(read).transpose()?;
        Ok((vertex, fragment))
    }

    /// Sets what the pane says (`text`'s lines; none: the picture is the shader's), and
    /// writes it to standard error when it changed (a script's view of the panel).
    fn set_status(&mut self, text: &str) {
        let lines: Vec<String> = text.lines().map(str::to_string).collect();
        if lines == self.status {
            return;
        }
        if lines.is_empty() {
            eprintln!("gouraud-view: the student's shader draws its pane");
        } else {
            eprintln!("gouraud-view: the student's pane has no picture:");
            for line in &lines {
                eprintln!("gouraud-view:   {line}");
            }
        }
        self.status = lines;
    }

    /// The student's picture of `scene` (its camera and lights as this frame's) at `width` x
    /// `height`, drawn by the worker; None when there is none (the status says why). The
    /// same frame asked again is the same picture, not drawn again.
    pub fn picture(&mut self, mut scene: Scene, width: u32, height: u32) -> Option<&RgbImage> {
        (scene.output.width, scene.output.height) = (width, height);
        let text = match gouraud::scene::scene_to_toml(&scene, "gouraud-view") {
            Ok(t) => t,
            Err(e) => {
                self.picture = None;
                self.set_status(&format!("the scene cannot be handed over: {e}"));
                return None;
            }
        };
        let key = (text, self.loaded);
        if self.last_request.as_ref() == Some(&key) {
            return self.picture.as_ref();
        }
        self.last_request = Some(key.clone());
        let (text, loaded) = key;
        self.picture = None;
        let job = self.job.clone()?;
        if self.stopped {
            return None;
        }
        let request = Request {
            scene: text,
            source: scene
                .source
                .clone()
                .unwrap_or_else(|| PathBuf::from("built-in scene")),
            loaded,
        };
        match self.ask(&job, &request, (width, height)) {
            Ok(Reply::Picture(image)) => {
                self.set_status("");
                self.picture = Some(image);
            }
            Ok(Reply::Refused(message)) => self.set_status(&message),
            Ok(Reply::Failed(message)) | Err(message) => {
                // No new worker at every frame for a machine that fails: the next save
                // tries again.
                self.stopped = true;
                self.set_status(&message);
                self.machine_failure.get_or_insert(message);
            }
            Ok(Reply::Ready | Reply::Prepared) => {
                self.set_status("the worker process answered out of turn");
            }
        }
        self.picture.as_ref()
    }

    /// Asks the worker (started first where there is none) for one frame, within the
    /// timeout; a worker past it is stopped, and none is started again until the files
    /// change.
    fn ask(&mut self, job: &Job, request: &Request, size: (u32, u32)) -> Result<Reply, String> {
        if self.worker.is_none() {
            self.worker = Some(Worker::spawn(job)?);
        }
        let worker = self.worker.as_mut().expect("started above");
        let line = serde_json::to_string(request).map_err(|e| e.to_string())?;
        worker.asked.store(packed(size.0, size.1), Ordering::SeqCst);
        if worker.send(&line).is_err() {
            self.worker = None;
            return Err("the student's worker process stopped".to_string());
        }
        // The preparation first, within its own limit; then the draw, within the timeout.
        let (reply, drawing) = match worker.replies.recv_timeout(PREPARATION) {
            Ok(Reply::Prepared) => (worker.replies.recv_timeout(self.timeout), true),
            other => (other, false),
        };
        match reply {
            Ok(reply) => Ok(reply),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                self.worker = None;
                self.stopped = true;
                // Not a failure of the machine: the student's shader is the one at fault
                // (its draw, or its pipeline's compile).
                let late = if drawing {
                    let s = self.timeout.as_secs_f64();
                    format!("the shader did not finish drawing a frame in {s} s (an endless loop?)")
                } else {
                    let s = PREPARATION.as_secs();
                    format!(
                        "the scene was not prepared for the shader in {s} s (its meshes, upload \
                         and pipeline, before any draw)"
                    )
                };
                let retry = "its process was stopped; save the file again to retry";
                Ok(Reply::Refused(format!("{}: {late}; {retry}", self.name())))
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let status = self.worker.take().and_then(Worker::end);
                Err(format!(
                    "the student's worker process stopped ({})",
                    status.map_or_else(|| "killed".to_string(), |s| s.to_string())
                ))
            }
        }
    }

    /// Ends the worker (waiting for its device's teardown and its validation check); an
    /// error where it failed or a failure of the machine was seen on the way.
    pub fn finish(mut self) -> Result<(), Failure> {
        self.end_worker();
        match self.machine_failure.take() {
            None => Ok(()),
            // A failure of the machine: not bad input (exit status 1).
            Some(message) => Err(anyhow::anyhow!("the student's pane: {message}").into()),
        }
    }
}
