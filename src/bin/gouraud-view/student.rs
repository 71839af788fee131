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

use std::io::{BufRead as _, BufReader, Read as _, Write as _};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

use gouraud::lang::Texts;
use gouraud::render::RgbImage;
use gouraud::scene::Scene;
use gouraud::student::{LiveScene, ShaderSource, StudentError, StudentShader};
use gouraud::vk::Gpu;

use crate::Failure;
use crate::source::Watch;

/// How long the worker may take to start (its device): far above the usual second, bounded
/// so that a worker that never starts cannot hold the viewer.
const STARTUP: Duration = Duration::from_secs(60);
/// How long the worker may take to prepare a frame's scene (parse, meshes, upload, the
/// pipeline's compile) before its draw: not the shader's running time, so not
/// `--shader-timeout`'s; far above a big mesh's seconds under validation.
const PREPARATION: Duration = Duration::from_secs(120);
/// How long the worker may take to end once told to (its device's teardown).
const ENDING: Duration = Duration::from_secs(20);

/// What the viewer hands a new worker (one JSON line on its standard input).
#[derive(Clone, serde::Serialize, serde::Deserialize)]
struct Job {
    vertex: (String, String),
    fragment: Option<(String, String)>,
    validate: bool,
    device: Option<String>,
}

/// One frame asked of the worker (one JSON line): the scene as a scene file, at the pane's
/// size, with the frame's camera and lights.
#[derive(serde::Serialize, serde::Deserialize)]
struct Request {
    scene: String,
    source: PathBuf,
    /// The viewer's reload count: a mesh file rewritten under the same scene text is a new
    /// scene to prepare, not the last one.
    loaded: u64,
}

/// A worker's answer to a line.
enum Reply {
    /// Its device is made (the answer to the job).
    Ready,
    /// The frame's scene is prepared: its draw begins (the first answer to a frame).
    Prepared,
    Picture(RgbImage),
    /// Bad input: the scene is one the shader cannot receive (by name), or the shader is
    /// refused for it.
    Refused(String),
    /// A failure of the machine.
    Failed(String),
}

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
    pub fn new(
        vertex_path: PathBuf,
        fragment_path: Option<PathBuf>,
        timeout: Duration,
        validate: bool,
        device: Option<String>,
    ) -> StudentPane {
        let watch = Watch::files(
            std::iter::once(vertex_path.clone())
                .chain(fragment_path.clone())
                .collect(),
        );
        let mut pane = StudentPane {
            vertex_path,
            fragment_path,
            watch,
            timeout,
            validate,
            device,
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
        pane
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

    /// Whether the pane has no picture (its status says why).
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
        if let Some(worker) = self.worker.take() {
            self.note_ending(worker.end());
        }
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
                vec![format!(
                    "{}: the shader compiler (naga) failed on this file; please report it",
                    vertex.name
                )]
            })?
            .map_err(|e| {
                e.to_string()
                    .lines()
                    .map(str::to_string)
                    .collect::<Vec<_>>()
            })?;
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
        match compiled {
            Ok(job) => {
                self.job = Some(job);
                self.set_status(Vec::new());
                eprintln!(
                    "gouraud-view: {} the student's shader {}",
                    if again { "reloaded" } else { "loaded" },
                    self.name()
                );
            }
            Err(lines) => {
                self.job = None;
                self.set_status(lines);
            }
        }
    }

    /// A worker's end: anything but success (its validation check, its teardown) is a
    /// failure of the machine.
    fn note_ending(&mut self, status: Option<std::process::ExitStatus>) {
        let why = match status {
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

    fn read(&self) -> Result<(ShaderSource, Option<ShaderSource>), Vec<String>> {
        let vertex = read_shader(&self.vertex_path)?;
        let fragment = self.fragment_path.as_deref().map(read_shader).transpose()?;
        Ok((vertex, fragment))
    }

    /// Sets what the pane says, and writes it to standard error when it changed (a script's
    /// view of the panel).
    fn set_status(&mut self, lines: Vec<String>) {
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
    pub fn picture(&mut self, scene: &Scene, width: u32, height: u32) -> Option<&RgbImage> {
        let mut scene = scene.clone();
        (scene.output.width, scene.output.height) = (width, height);
        let text = match gouraud::scene::scene_to_toml(&scene, "gouraud-view") {
            Ok(t) => t,
            Err(e) => {
                self.picture = None;
                self.set_status(vec![format!("the scene cannot be handed over: {e}")]);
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
                self.set_status(Vec::new());
                self.picture = Some(image);
            }
            Ok(Reply::Refused(message)) => {
                self.set_status(message.lines().map(str::to_string).collect());
            }
            Ok(Reply::Failed(message)) | Err(message) => {
                // No new worker at every frame for a machine that fails: the next save
                // tries again.
                self.stopped = true;
                self.machine_failure.get_or_insert(message.clone());
                self.set_status(message.lines().map(str::to_string).collect());
            }
            Ok(Reply::Ready | Reply::Prepared) => {
                self.set_status(vec!["the worker process answered out of turn".to_string()]);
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
                let reason = if drawing {
                    format!(
                        "{}: the shader did not finish drawing a frame in {} s (an endless \
                         loop?); its process was stopped; save the file again to retry",
                        self.name(),
                        self.timeout.as_secs_f64()
                    )
                } else {
                    format!(
                        "{}: the scene was not prepared for the shader in {} s (its meshes, \
                         upload and pipeline, before any draw); its process was stopped; save \
                         the file again to retry",
                        self.name(),
                        PREPARATION.as_secs()
                    )
                };
                self.set_status(vec![reason]);
                Ok(Reply::Refused(self.status.join("\n")))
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
        if let Some(worker) = self.worker.take() {
            self.note_ending(worker.end());
        }
        match self.machine_failure.take() {
            None => Ok(()),
            Some(message) => Err(Failure {
                error: anyhow::anyhow!("the student's pane: {message}"),
                bad_input: false,
            }),
        }
    }
}

/// The library's reader (`gouraud check`'s): a folder, more than 1 MiB or text that is
/// not UTF-8 is refused by name.
fn read_shader(path: &Path) -> Result<ShaderSource, Vec<String>> {
    ShaderSource::read(path).map_err(|e| e.to_string().lines().map(str::to_string).collect())
}

/// The worker process, its input, and its answers as they arrive.
struct Worker {
    child: Child,
    stdin: Option<ChildStdin>,
    replies: mpsc::Receiver<Reply>,
    asked: AskedSize,
}

impl Worker {
    /// Starts a worker for `job` and waits for its device.
    fn spawn(job: &Job) -> Result<Worker, String> {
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
            stdin: child.stdin.take(),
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

    fn send(&mut self, line: &str) -> std::io::Result<()> {
        let stdin = self
            .stdin
            .as_mut()
            .ok_or_else(|| std::io::Error::other("closed"))?;
        stdin.write_all(line.as_bytes())?;
        stdin.write_all(b"\n")?;
        stdin.flush()
    }

    /// Closes its input (its sign to end), waits for it within `ENDING` (killed after), and
    /// says how it ended (None: killed).
    fn end(mut self) -> Option<std::process::ExitStatus> {
        drop(self.stdin.take());
        let until = Instant::now() + ENDING;
        while Instant::now() < until {
            match self.child.try_wait() {
                Ok(Some(status)) => return Some(status),
                Ok(None) => std::thread::sleep(Duration::from_millis(10)),
                Err(_) => break,
            }
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        None
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // A worker not ended by `end` (a timeout, a reload) is stopped: it may be drawing.
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// The picture size the worker was last asked for (`width << 32 | height`), shared with the
/// thread that reads its answers.
type AskedSize = Arc<AtomicU64>;

fn packed(width: u32, height: u32) -> u64 {
    (u64::from(width) << 32) | u64::from(height)
}

/// The worker's answers, from its protocol pipe: a line each, a picture's bytes after its
/// line. Anything else (a picture of another size than asked, a payload that is not its
/// JSON, a line of no reply) is a protocol error, the last answer read: after it the
/// stream cannot be trusted to be in step.
fn read_replies(stdout: impl std::io::Read, asked: AskedSize, send: mpsc::Sender<Reply>) {
    let mut out = BufReader::new(stdout);
    let mut line = String::new();
    let protocol = |what: String| {
        Reply::Failed(format!(
            "the student's worker process broke the protocol: {what}"
        ))
    };
    loop {
        line.clear();
        if out.read_line(&mut line).map_or(true, |n| n == 0) {
            return;
        }
        let said = line.trim_end();
        let (word, rest) = said.split_once(' ').unwrap_or((said, ""));
        let payload = || serde_json::from_str::<String>(rest).ok();
        let reply = match word {
            "ready" if rest.is_empty() => Reply::Ready,
            "prepared" if rest.is_empty() => Reply::Prepared,
            "picture" => {
                let dims: Vec<u32> = rest.split(' ').filter_map(|w| w.parse().ok()).collect();
                let asked = asked.load(Ordering::SeqCst);
                match dims[..] {
                    [w, h] if packed(w, h) == asked => {
                        let mut pixels = vec![0u8; 3 * w as usize * h as usize];
                        if out.read_exact(&mut pixels).is_err() {
                            return;
                        }
                        match RgbImage::from_raw(w, h, pixels) {
                            Some(image) => Reply::Picture(image),
                            None => return,
                        }
                    }
                    _ => protocol(format!(
                        "a picture '{said}' where {} x {} was asked",
                        asked >> 32,
                        asked & u64::from(u32::MAX)
                    )),
                }
            }
            "refused" => payload().map_or_else(|| protocol(format!("'{said}'")), Reply::Refused),
            "failed" => payload().map_or_else(|| protocol(format!("'{said}'")), Reply::Failed),
            _ => protocol(format!("'{said}'")),
        };
        let last = matches!(&reply, Reply::Failed(m) if m.contains("broke the protocol"));
        if send.send(reply).is_err() || last {
            return;
        }
    }
}

/// `gouraud-view --student-worker`: reads a job (one JSON line), makes its device, says
/// `ready`, then draws each frame asked for (one JSON line each) and answers
/// `prepared` once the frame's scene is, then `picture W H` and the picture's bytes, or
/// `refused "why"` / `failed "why"` (at either step); ends when its
/// input does, after the validation check (exit 1 on any message).
pub fn worker(settings: &gouraud::Settings) -> Result<(), Failure> {
    die_with_the_viewer();
    let mut out = protocol_output()?;
    let mut input = std::io::stdin().lock();
    let mut line = String::new();
    input.read_line(&mut line)?;
    let job: Job = serde_json::from_str(&line)?;
    let shader = StudentShader::new(
        ShaderSource {
            name: job.vertex.0,
            text: job.vertex.1,
        },
        job.fragment.map(|(name, text)| ShaderSource { name, text }),
    )?;
    let gpu = match Gpu::new(&settings.gpu_options(job.validate, job.device)) {
        Ok(gpu) => gpu,
        Err(e) => {
            writeln!(out, "failed {}", serde_json::to_string(&e.to_string())?)?;
            return Err(e.into());
        }
    };
    writeln!(out, "ready")?;
    out.flush()?;
    let mut live: Option<(u64, LiveScene)> = None;
    loop {
        line.clear();
        if input.read_line(&mut line)? == 0 {
            break;
        }
        let request: Request = serde_json::from_str(&line)?;
        let drawn = match prepare(&gpu, &shader, &mut live, &request) {
            Ok(scene) => {
                // The viewer times the draw alone, from here.
                writeln!(out, "prepared")?;
                out.flush()?;
                live.as_mut().expect("prepared").1.render(&scene)
            }
            Err(e) => Err(e),
        };
        match drawn {
            Ok(image) => {
                writeln!(out, "picture {} {}", image.width(), image.height())?;
                out.write_all(image.as_raw())?;
            }
            Err(e) => {
                let word = if e.is_bad_input() {
                    "refused"
                } else {
                    "failed"
                };
                writeln!(out, "{word} {}", serde_json::to_string(&e.to_string())?)?;
            }
        }
        out.flush()?;
    }
    drop(live);
    let log = gpu.validation_log().clone();
    drop(gpu);
    gouraud::render::check_log(&log)?;
    Ok(())
}

/// The worker's answers go to what was its standard output; on Unix that output is then
/// pointed at standard error, so that a line printed by anything else in the process (a
/// driver, a layer, a library) is a line of the log, not one the viewer reads as an answer.
fn protocol_output() -> std::io::Result<std::io::BufWriter<Box<dyn std::io::Write>>> {
    std::io::stdout().flush()?;
    #[cfg(unix)]
    {
        use std::os::fd::{FromRawFd as _, OwnedFd};
        // SAFETY: dup and dup2 take and make only descriptors; the duplicate is owned here
        // alone.
        // SAFETY: dup makes a descriptor owned here alone; dup2 only repoints descriptor 1.
        let protocol = match unsafe { libc::dup(libc::STDOUT_FILENO) } {
            fd if fd < 0 => return Err(std::io::Error::last_os_error()),
            fd => unsafe { OwnedFd::from_raw_fd(fd) },
        };
        if unsafe { libc::dup2(libc::STDERR_FILENO, libc::STDOUT_FILENO) } < 0 {
            return Err(std::io::Error::last_os_error());
        }
        Ok(std::io::BufWriter::new(Box::new(std::fs::File::from(
            protocol,
        ))))
    }
    #[cfg(not(unix))]
    Ok(std::io::BufWriter::new(Box::new(std::io::stdout())))
}

/// A viewer ended by a signal has no teardown to stop its worker, and a worker busy with an
/// endless frame reads no closed input: on Linux the kernel kills it with the viewer
/// (PR_SET_PDEATHSIG). Elsewhere it ends once its frame does and it reads its closed input.
/// The signal comes when the *thread* that spawned the worker ends: the viewer spawns it from
/// its event loop's (main) thread, which lives as long as the viewer.
fn die_with_the_viewer() {
    #[cfg(target_os = "linux")]
    // SAFETY: PR_SET_PDEATHSIG only records a signal number for this process.
    if unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) } != 0 {
        // Not fatal: the worker still ends once its frame does and its input is closed.
        eprintln!(
            "gouraud-view: the student's worker cannot be tied to the viewer's life: {}",
            std::io::Error::last_os_error()
        );
    }
}

/// One frame's scene, parsed back, and `live` prepared for it: anew where it is not the last
/// one but for the camera and lights (or the viewer reloaded its files since).
fn prepare(
    gpu: &std::sync::Arc<Gpu>,
    shader: &StudentShader,
    live: &mut Option<(u64, LiveScene)>,
    request: &Request,
) -> Result<Scene, StudentError> {
    let scene = gouraud::scene::parse_scene_str(&request.scene, &request.source)
        .map_err(|e| StudentError::Render(e.into()))?;
    if !live
        .as_ref()
        .is_some_and(|(loaded, l)| *loaded == request.loaded && l.takes(&scene))
    {
        *live = None;
        *live = Some((request.loaded, LiveScene::new(gpu, shader, &scene)?));
        eprintln!("gouraud-view: the student's worker prepared the scene");
    }
    Ok(scene)
}

/// What the UI paints over the panes of `--shader`: each pane's label, and where the student
/// has no picture, grey over their pane (with the reason) and over the difference (which
/// would otherwise be black, as for no difference).
pub struct PaneLabels {
    labels: Vec<(crate::panes::PaneRect, String)>,
    /// The student's pane, when it has no picture, and why.
    no_picture: Option<(crate::panes::PaneRect, Vec<String>)>,
    no_difference: Option<crate::panes::PaneRect>,
}

/// The grey a student's pane without a picture shows (no scene's background is exactly it
/// by chance alone; the message says why anyway).
pub const NO_PICTURE_GREY: u8 = 96;

impl PaneLabels {
    pub fn new(panes: &crate::panes::Panes, student: &StudentPane, texts: &Texts) -> PaneLabels {
        use crate::panes::PaneMode;
        let mut labels = Vec::new();
        let mut no_picture = None;
        let mut no_difference = None;
        for pane in &panes.panes {
            let label = match pane.mode {
                PaneMode::Shading(m) => texts.get(
                    "view-pane-lecture",
                    &[("mode", crate::save::mode_name(m).to_string())],
                ),
                PaneMode::Student => {
                    if !student.has_picture() {
                        no_picture = Some((pane.rect, student.status_lines(texts)));
                    }
                    texts.get("view-pane-yours", &[("file", student.name())])
                }
                PaneMode::StudentDiff => {
                    if !student.has_picture() {
                        no_difference = Some(pane.rect);
                    }
                    texts.get(
                        "view-pane-difference",
                        &[("scale", crate::panes::DIFF_SCALE.to_string())],
                    )
                }
                PaneMode::Diff => "diff".to_string(),
            };
            labels.push((pane.rect, label));
        }
        PaneLabels {
            labels,
            no_picture,
            no_difference,
        }
    }

    /// What it shows, for the UI's reuse check.
    pub fn text(&self) -> Vec<String> {
        let mut lines: Vec<String> = self.labels.iter().map(|(_, l)| l.clone()).collect();
        if let Some((_, why)) = &self.no_picture {
            lines.extend(why.iter().cloned());
        }
        lines
    }

    pub fn paint(&self, ctx: &egui::Context, pixels_per_point: f32) {
        let painter = ctx.layer_painter(egui::LayerId::background());
        let area = |rect: crate::panes::PaneRect| {
            egui::Rect::from_min_size(
                egui::pos2(
                    rect.x as f32 / pixels_per_point,
                    rect.y as f32 / pixels_per_point,
                ),
                egui::vec2(
                    rect.width as f32 / pixels_per_point,
                    rect.height as f32 / pixels_per_point,
                ),
            )
        };
        let grey = egui::Color32::from_gray(NO_PICTURE_GREY);
        if let Some(rect) = self.no_difference {
            painter.rect_filled(area(rect), 0.0, grey);
        }
        if let Some((rect, why)) = &self.no_picture {
            let area = area(*rect);
            painter.rect_filled(area, 0.0, grey);
            let text = why.join("\n");
            let galley = painter.layout(
                text,
                egui::FontId::monospace(11.0),
                egui::Color32::WHITE,
                (area.width() - 12.0).max(10.0),
            );
            painter.galley(
                area.min + egui::vec2(6.0, 6.0),
                galley,
                egui::Color32::WHITE,
            );
        }
        for (rect, label) in &self.labels {
            // In the strip above the pane.
            let at = egui::pos2(area(*rect).min.x, 0.0) + egui::vec2(6.0, 3.0);
            let galley = painter.layout_no_wrap(
                label.clone(),
                egui::FontId::proportional(12.0),
                egui::Color32::WHITE,
            );
            let back = egui::Rect::from_min_size(at, galley.size()).expand(2.0);
            painter.rect_filled(back, 2.0, egui::Color32::from_black_alpha(160));
            painter.galley(at, galley, egui::Color32::WHITE);
        }
    }
}

/// The panel's section on the student's shader: what it says, monospace (the messages are
/// `FILE:LINE:COL: ...`).
pub fn panel_section(ui: &mut egui::Ui, lines: &[String], texts: &Texts) {
    egui::CollapsingHeader::new(texts.get("view-student", &[]))
        .default_open(true)
        .show(ui, |ui| {
            egui::ScrollArea::horizontal().show(ui, |ui| {
                ui.label(egui::RichText::new(lines.join("\n")).monospace().size(10.0));
            });
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn replies(stream: &[u8], asked: (u32, u32)) -> Vec<Reply> {
        let (send, receive) = mpsc::channel();
        let size = AskedSize::new(AtomicU64::new(packed(asked.0, asked.1)));
        read_replies(stream, size, send);
        receive.try_iter().collect()
    }

    fn failure(reply: &Reply) -> &str {
        match reply {
            Reply::Failed(m) => m,
            _ => panic!("not a failure"),
        }
    }

    #[test]
    fn a_picture_of_the_size_asked_is_read_with_its_bytes() {
        let mut stream = b"picture 2 1\n".to_vec();
        stream.extend([1, 2, 3, 4, 5, 6]);
        stream.extend(b"refused \"why\"\n");
        let got = replies(&stream, (2, 1));
        assert_eq!(got.len(), 2);
        let Reply::Picture(image) = &got[0] else {
            panic!("not a picture")
        };
        assert_eq!(image.as_raw(), &[1, 2, 3, 4, 5, 6]);
        assert!(matches!(&got[1], Reply::Refused(m) if m == "why"));
    }

    #[test]
    fn a_picture_of_another_size_is_a_protocol_error_before_any_allocation() {
        // 4e9 x 4e9 would be an allocation of 4.8e19 bytes.
        for header in [
            "picture 4000000000 4000000000\n",
            "picture 3 1\n",
            "picture 2\n",
        ] {
            let got = replies(header.as_bytes(), (2, 1));
            assert_eq!(got.len(), 1, "{header}");
            let message = failure(&got[0]);
            assert!(message.contains("broke the protocol"), "{message}");
            assert!(message.contains("2 x 1 was asked"), "{message}");
        }
    }

    #[test]
    fn an_unparsable_payload_or_a_stray_line_is_a_protocol_error_and_the_last_answer() {
        for stream in [
            "refused not json\nready\n",
            "failed\nready\n",
            "hello\nready\n",
        ] {
            let got = replies(stream.as_bytes(), (2, 1));
            assert_eq!(got.len(), 1, "{stream}");
            let message = failure(&got[0]);
            assert!(message.contains("broke the protocol"), "{message}");
            assert!(
                message.contains(stream.lines().next().unwrap()),
                "{message}"
            );
        }
    }
}
