//! The worker process's own side (`gouraud-view --student-worker`): its device, the student's
//! pipelines and the frames it draws.

use std::io::{BufRead as _, Write as _};

use gouraud::scene::Scene;
use gouraud::student::{LiveScene, ShaderSource, StudentError, StudentShader};
use gouraud::vk::Gpu;

use super::protocol::{Job, Request};
use crate::Failure;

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
    let source = |(name, text)| ShaderSource { name, text };
    let shader = StudentShader::new(source(job.vertex), job.fragment.map(source))?;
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
    for line in input.lines() {
        let request: Request = serde_json::from_str(&line?)?;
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
