//! `gouraud check STUDENT.vert [SCENE.toml ...]`: a student's own GLSL 330 vertex shader
//! against the lecture, term by term (`gouraud::student`, docs/shaders.md). Exit 0 when every
//! scene is within the tolerance, 1 when one differs (or the shader does not finish a frame
//! within --timeout), 2 on bad input (a compile error at the student's FILE:LINE:COL, a
//! shader that writes no gl_Position or fcolor, a scene it cannot receive).
//!
//! The student's pictures are drawn in a worker process (this binary, `check-worker`), on a
//! device of its own: a shader that loops forever keeps its queue busy for good, and a device
//! whose queue never idles cannot be destroyed, so the worker is killed after the timeout
//! and this process's device, which never ran the student's shader, is dropped cleanly.

use std::io::{BufRead as _, BufReader, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use gouraud::Settings;
use gouraud::probe;
use gouraud::render::{self, RgbImage};
use gouraud::student::{
    self, CheckScene, Frame, SceneVerdict, ShaderSource, StudentError, StudentShader, scenes,
};
use gouraud::vk::Gpu;

use super::{DeviceArgs, Failure, bad_input, gpu_options};

#[derive(clap::Args)]
pub struct CheckArgs {
    /// The student's vertex shader (GLSL 330, the course's interface: docs/shaders.md).
    shader: PathBuf,
    /// Scene files to check with (default: the built-in set that covers the lecture).
    scenes: Vec<PathBuf>,
    /// The student's fragment shader (default: FragColor = vec4(fcolor, 1.0)).
    #[arg(long, value_name = "STUDENT.frag")]
    frag: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Write a heat map of each scene (where the pictures differ) into DIR, DIR/SCENE.png.
    #[arg(long, value_name = "DIR")]
    heat: Option<PathBuf>,
    /// Seconds a frame of the student's shader may take before the check gives up on it.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    timeout: f64,
    #[command(flatten)]
    device: DeviceArgs,
}

/// What the parent hands the worker (as JSON on its standard input).
#[derive(serde::Serialize, serde::Deserialize)]
struct Job {
    vertex: ShaderSource,
    fragment: Option<ShaderSource>,
    /// Per scene: a built-in scene's name, or a scene file.
    scenes: Vec<SceneRef>,
    /// Where the worker writes frame K as `K.rgb` (width * height * 3 bytes).
    dir: PathBuf,
    device: DeviceArgs,
}

#[derive(serde::Serialize, serde::Deserialize)]
enum SceneRef {
    Builtin(String),
    File(PathBuf),
}

fn load_scenes(refs: &[SceneRef]) -> Result<Vec<CheckScene>, Failure> {
    let mut scenes = refs
        .iter()
        .map(|r| match r {
            SceneRef::Builtin(name) => scenes::builtin_named(name)
                .ok_or_else(|| bad_input(format!("no built-in check scene `{name}`"))),
            SceneRef::File(path) => scenes::from_file(path).map_err(Failure::from),
        })
        .collect::<Result<Vec<_>, _>>()?;
    unique_names(scenes.iter_mut().map(|s| &mut s.name));
    Ok(scenes)
}

/// Scenes are named by their file's stem, so two files of one name in different folders
/// (`a/x.toml`, `b/x.toml`) would share a verdict name and a heat map: the second and later
/// become `x-2`, `x-3` ... in the order given (a name already taken is skipped).
fn unique_names<'a>(names: impl IntoIterator<Item = &'a mut String>) {
    let names: Vec<&mut String> = names.into_iter().collect();
    let mut taken: std::collections::HashSet<String> = std::collections::HashSet::new();
    let firsts: std::collections::HashSet<String> = names.iter().map(|n| n.to_string()).collect();
    for name in names {
        if taken.insert(name.clone()) {
            continue;
        }
        let unique = (2..)
            .map(|k| format!("{name}-{k}"))
            .find(|n| !taken.contains(n) && !firsts.contains(n))
            .expect("an unused suffix");
        taken.insert(unique.clone());
        *name = unique;
    }
}

pub fn run(args: CheckArgs, settings: &Settings) -> Result<(), Failure> {
    if !(args.timeout > 0.0 && args.timeout.is_finite()) {
        return Err(bad_input(format!(
            "--timeout {}: must be a number of seconds above 0",
            args.timeout
        )));
    }
    let vertex = ShaderSource::read(&args.shader)?;
    let fragment = args.frag.as_deref().map(ShaderSource::read).transpose()?;
    let shader = StudentShader::new(vertex.clone(), fragment.clone())?;
    for note in &shader.interface().notes {
        eprintln!("gouraud: note: {note}");
    }
    let refs: Vec<SceneRef> = if args.scenes.is_empty() {
        student::BUILTIN_SCENES
            .iter()
            .map(|(name, _, _)| SceneRef::Builtin(name.to_string()))
            .collect()
    } else {
        args.scenes.iter().cloned().map(SceneRef::File).collect()
    };
    let scenes = load_scenes(&refs)?;
    check_receivable(&shader, &scenes)?;

    let dir = tempfile::tempdir().context("cannot make a folder for the student's pictures")?;
    let job = Job {
        vertex,
        fragment,
        scenes: refs,
        dir: dir.path().to_path_buf(),
        device: args.device,
    };
    // The worker draws the student's pictures while this process draws the lecture's.
    let mut worker = Worker::spawn(&job)?;
    let gpu = Gpu::new(&gpu_options(&job.device, settings))?;
    let mut lecture = Vec::with_capacity(scenes.len());
    for scene in &scenes {
        lecture.push(student::lecture_pictures(&gpu, scene)?);
    }
    let frames = student::frame_count(&scenes);
    let yours = worker.collect(frames, Duration::from_secs_f64(args.timeout), &job.dir)?;
    let (judged, heat_maps) = judge(&scenes, &lecture, &yours, args.heat.is_some());
    drop(lecture);
    crate::finish(gpu)?;

    if let Some(dir) = &args.heat {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("{}: cannot make the folder: {e}", dir.display()))?;
        for (name, map) in &heat_maps {
            gouraud::output::write_png(map, &dir.join(format!("{name}.png")))?;
        }
    }
    if args.json {
        println!("{}", json(&judged));
    } else {
        print!("{}", text(&args.shader, &judged));
    }
    let differ: Vec<&str> = judged
        .iter()
        .filter(|(v, _)| !v.pass)
        .map(|(v, _)| v.scene.as_str())
        .collect();
    if differ.is_empty() {
        Ok(())
    } else {
        Err(anyhow::anyhow!(
            "{}: {} of {} scenes differ from the lecture: {}",
            args.shader.display(),
            differ.len(),
            judged.len(),
            differ.join(", ")
        )
        .into())
    }
}

/// Every scene the shader cannot receive, named before anything is drawn, scenes refused for
/// the same reasons together.
fn check_receivable(shader: &StudentShader, scenes: &[CheckScene]) -> Result<(), Failure> {
    let mut refused: Vec<(Vec<String>, String)> = Vec::new();
    for scene in scenes {
        let prepared = render::prepare(&scene.scene)?;
        match student::check_scene(shader, scene, &prepared) {
            Ok(()) => {}
            Err(StudentError::Scene { scene, message }) => {
                match refused.iter_mut().find(|(_, m)| *m == message) {
                    Some((names, _)) => names.push(scene),
                    None => refused.push((vec![scene], message)),
                }
            }
            Err(e) => return Err(e.into()),
        }
    }
    if refused.is_empty() {
        return Ok(());
    }
    let lines = refused
        .iter()
        .map(|(names, message)| format!("{}: {message}", names.join(", ")));
    Err(bad_input(crate::joined(lines, "\n")))
}

/// A scene's verdict and the lecture's probe of its worst pixel.
type Judged = (SceneVerdict, Option<probe::PixelProbe>);

/// Each scene's verdict (the student's pictures `yours`, in frame order, against the
/// lecture's) with the lecture's probe of its worst pixel, and with `heat`, its heat map.
fn judge(
    scenes: &[CheckScene],
    lecture: &[Vec<student::LecturePicture>],
    yours: &[RgbImage],
    heat: bool,
) -> (Vec<Judged>, Vec<(String, RgbImage)>) {
    let mut judged = Vec::new();
    let mut heat_maps = Vec::new();
    let mut yours = yours.iter();
    for (scene, pictures) in scenes.iter().zip(lecture) {
        // The student's pictures, one a pass, in the lecture's order.
        let pairs: Vec<(&'static str, &RgbImage, &RgbImage)> = pictures
            .iter()
            .zip(yours.by_ref())
            .map(|(p, y)| (p.pass.term, &p.image, y))
            .collect();
        let verdict = student::scene_verdict(&scene.name, &pairs);
        let last = pictures.last().expect("a scene has a pass");
        let probe = probe::probe_pixels(&last.prepared, &last.image, &[verdict.worst.pixel])
            .ok()
            .and_then(|mut p| p.pop());
        if heat {
            let (_, l, y) = pairs.last().expect("a scene has a pass");
            heat_maps.push((scene.name.clone(), gouraud::reference::heat_map(l, y)));
        }
        judged.push((verdict, probe));
    }
    (judged, heat_maps)
}

fn json(judged: &[Judged]) -> String {
    let scenes: Vec<serde_json::Value> = judged
        .iter()
        .map(|(v, p)| {
            let terms: serde_json::Map<_, _> = v
                .terms
                .iter()
                .map(|(t, s)| (t.to_string(), s.name().into()))
                .collect();
            serde_json::json!({
                "scene": v.scene,
                "pass": v.pass,
                "max_diff": v.max_diff,
                "flip_mean": v.flip_mean,
                "terms": terms,
                "first_difference": v.first_difference,
                "worst": {
                    "pixel": [v.worst.pixel.0, v.worst.pixel.1],
                    "yours": v.worst.yours,
                    "lecture": v.worst.lecture,
                    "probe": p.as_ref().map(|p| p.to_json()),
                },
            })
        })
        .collect();
    serde_json::json!({
        "pass": judged.iter().all(|(v, _)| v.pass),
        "tolerance": {
            "levels": student::TOLERANCE_LEVELS,
            "share": student::TOLERANCE_SHARE,
        },
        "scenes": scenes,
    })
    .to_string()
}

fn text(shader: &Path, judged: &[Judged]) -> String {
    let mut out = format!(
        "{} against the lecture\ntolerance: {}\n",
        shader.display(),
        student::tolerance_text()
    );
    for (v, p) in judged {
        let terms = v.terms.iter().map(|(t, s)| format!("{t} {}", s.name()));
        out.push_str(&format!(
            "\n{}: {} (max diff {}, FLIP mean {:.4}; {})\n",
            v.scene,
            if v.pass { "pass" } else { "DIFFERS" },
            v.max_diff,
            v.flip_mean,
            crate::joined(terms, ", ")
        ));
        if let Some(term) = v.first_difference {
            let pass = v.passes.iter().find(|p| p.term == term).expect("its pass");
            out.push_str(&format!(
                "  the {term} term differs: with {}, {:.2}% of the pixels are more than {} level \
                 off (up to {})\n",
                upto(term),
                100.0 * pass.beyond,
                student::TOLERANCE_LEVELS,
                pass.max_diff
            ));
            let (x, y) = v.worst.pixel;
            out.push_str(&format!(
                "  worst pixel {x},{y}: yours {:?}, the lecture's {:?}\n",
                v.worst.yours, v.worst.lecture
            ));
            if let Some(p) = p {
                out.push_str("  the lecture's numbers there (gouraud probe):\n");
                out.extend(p.to_text().lines().map(|line| format!("    {line}\n")));
            }
        }
    }
    let passed = judged.iter().filter(|(v, _)| v.pass).count();
    out.push_str(&format!("\n{passed} of {} scenes pass\n", judged.len()));
    out
}

/// The terms a pass draws, for a reader.
fn upto(term: &str) -> &'static str {
    match term {
        "ambient" => "the ambient term alone",
        "diffuse" => "ambient + diffuse",
        _ => "all three terms",
    }
}

/// The worker process and what it reports, line by line, each with when it arrived.
struct Worker {
    child: Child,
    lines: mpsc::Receiver<(Instant, String)>,
    stderr: Option<std::thread::JoinHandle<String>>,
}

impl Worker {
    fn spawn(job: &Job) -> Result<Worker, Failure> {
        let exe = std::env::current_exe().context("cannot find the gouraud binary")?;
        let mut child = Command::new(exe)
            .arg("check-worker")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .context("cannot start the worker process")?;
        let input = serde_json::to_vec(job).context("the worker's job as JSON")?;
        let mut stdin = child.stdin.take().expect("piped");
        stdin
            .write_all(&input)
            .context("cannot hand the worker its job")?;
        drop(stdin);
        let stdout = child.stdout.take().expect("piped");
        let (send, lines) = mpsc::channel();
        // Each line stamped as it arrives, until the output ends or the receiver is gone.
        std::thread::spawn(move || {
            let mut lines = BufReader::new(stdout).lines().map_while(Result::ok);
            let _ = lines.try_for_each(|line| send.send((Instant::now(), line)));
        });
        let stderr = child.stderr.take().expect("piped");
        let stderr =
            std::thread::spawn(move || std::io::read_to_string(stderr).unwrap_or_default());
        Ok(Worker {
            child,
            lines,
            stderr: Some(stderr),
        })
    }

    /// The worker's `frames` pictures, in order; it is killed when a frame takes longer than
    /// `timeout` (from the moment it started it to the moment it said it was drawn).
    fn collect(
        &mut self,
        frames: usize,
        timeout: Duration,
        dir: &Path,
    ) -> Result<Vec<RgbImage>, Failure> {
        let mut out = Vec::with_capacity(frames);
        // Starting (a device, the pipelines' compilation) has a generous bound of its own.
        let startup = Duration::from_secs(120).max(timeout);
        // When the frame being drawn started.
        let mut started: Option<Instant> = None;
        let mut last = Instant::now();
        while out.len() < frames {
            let deadline = started.map_or(last + startup, |at| at + timeout);
            let wait = deadline.saturating_duration_since(Instant::now());
            let (at, line) = match self.lines.recv_timeout(wait) {
                Ok((at, _)) if started.is_some_and(|s| at > s + timeout) => {
                    return Err(self.timed_out(timeout));
                }
                Ok(m) => m,
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    return Err(if started.is_some() {
                        self.timed_out(timeout)
                    } else {
                        self.failed("the worker did not start in time")
                    });
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(self.failed("the worker stopped"));
                }
            };
            last = at;
            // `frame K` or `done K W H`.
            let words: Vec<&str> = line.split_whitespace().collect();
            let number = |i: usize| words.get(i).and_then(|w| w.parse::<u32>().ok());
            match (words.first().copied(), number(1), number(2), number(3)) {
                (Some("frame"), Some(_), _, _) => started = Some(at),
                (Some("done"), Some(k), Some(w), Some(h)) => {
                    let bytes = std::fs::read(dir.join(format!("{k}.rgb")))
                        .context("cannot read the worker's picture")?;
                    let image = RgbImage::from_raw(w, h, bytes)
                        .ok_or_else(|| anyhow::anyhow!("the worker's picture {k} is cut short"))?;
                    out.push(image);
                    started = None;
                }
                _ => return Err(self.failed(&format!("a bad report: {line}"))),
            }
        }
        let status = self.child.wait().context("waiting for the worker")?;
        if !status.success() {
            return Err(self.failed("the worker failed after its last picture"));
        }
        Ok(out)
    }

    fn stop(&mut self) -> String {
        let _ = self.child.kill();
        let _ = self.child.wait();
        self.stderr
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default()
    }

    fn timed_out(&mut self, timeout: Duration) -> Failure {
        self.stop();
        anyhow::anyhow!(
            "the shader did not finish in {} s (a frame of the student's shader: an endless \
             loop?); its process was stopped",
            timeout.as_secs_f64()
        )
        .into()
    }

    /// The worker's own error (it exits 2 on bad input), or `what`. A worker that has closed
    /// its output is ending and is waited for; one still running is stopped.
    fn failed(&mut self, what: &str) -> Failure {
        let code = match self.lines.try_recv() {
            Err(mpsc::TryRecvError::Disconnected) => self.child.wait().ok().and_then(|s| s.code()),
            _ => None,
        };
        let stderr = self.stop();
        // Its error and everything after it (a validation report spans lines).
        let message = stderr
            .split_once("gouraud: error: ")
            .map_or("", |(_, message)| message.trim_end());
        Failure {
            error: if message.is_empty() {
                anyhow::anyhow!("drawing the student's pictures: {what}\n{stderr}")
            } else {
                anyhow::anyhow!("drawing the student's pictures: {message}")
            },
            bad_input: code == Some(2),
        }
    }
}

impl Drop for Worker {
    /// Stops a worker still running (kill is a no-op on one already waited for).
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// `gouraud check-worker`: reads a job on standard input, draws the student's pictures and
/// reports `frame K` before and `done K W H` after each (the picture in `DIR/K.rgb`).
pub fn worker(settings: &Settings) -> Result<(), Failure> {
    let mut input = Vec::new();
    std::io::Read::read_to_end(&mut std::io::stdin(), &mut input).context("reading the job")?;
    let job: Job = serde_json::from_slice(&input).context("the job is not what check sends")?;
    let shader = StudentShader::new(job.vertex, job.fragment)?;
    let scenes = load_scenes(&job.scenes)?;
    let gpu = Gpu::new(&gpu_options(&job.device, settings))?;
    let internal = |message| StudentError::Vulkan(gouraud::vk::VkError::Internal(message));
    let mut stdout = std::io::stdout().lock();
    let mut say = |line: String| -> Result<(), StudentError> {
        writeln!(stdout, "{line}")
            .and_then(|_| stdout.flush())
            .map_err(|e| internal(e.to_string()))
    };
    student::student_pictures(&gpu, &shader, &scenes, |frame| match frame {
        Frame::Started(k) => say(format!("frame {k}")),
        Frame::Finished(k, image) => {
            std::fs::write(job.dir.join(format!("{k}.rgb")), image.as_raw())
                .map_err(|e| internal(format!("cannot write a picture: {e}")))?;
            say(format!("done {k} {} {}", image.width(), image.height()))
        }
    })?;
    Ok(crate::finish(gpu)?)
}

#[cfg(test)]
mod tests {
    use super::unique_names;

    #[test]
    fn scenes_of_one_name_get_numbered_suffixes() {
        let mut names: Vec<String> = ["x", "y", "x", "x-2", "x"].map(String::from).to_vec();
        unique_names(&mut names);
        // "x-2" is a file's own name, so the second "x" skips it.
        assert_eq!(names, ["x", "y", "x-3", "x-2", "x-4"]);
        let mut plain: Vec<String> = ["a", "b"].map(String::from).to_vec();
        unique_names(&mut plain);
        assert_eq!(plain, ["a", "b"]);
    }
}
