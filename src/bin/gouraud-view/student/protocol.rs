//! What the viewer and its student worker say to each other: a job and frames asked (a JSON
//! line each) and the worker's answers (a line each, a picture's bytes after its line).

use std::io::{BufRead as _, BufReader, Read as _};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, mpsc};

use gouraud::render::RgbImage;

/// What the viewer hands a new worker (one JSON line on its standard input).
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub(super) struct Job {
    pub(super) vertex: (String, String),
    pub(super) fragment: Option<(String, String)>,
    pub(super) validate: bool,
    pub(super) device: Option<String>,
}

/// One frame asked of the worker (one JSON line): the scene as a scene file, at the pane's
/// size, with the frame's camera and lights.
#[derive(serde::Serialize, serde::Deserialize)]
pub(super) struct Request {
    pub(super) scene: String,
    pub(super) source: PathBuf,
    /// The viewer's reload count: a mesh file rewritten under the same scene text is a new
    /// scene to prepare, not the last one.
    pub(super) loaded: u64,
}

/// A worker's answer to a line.
pub(super) enum Reply {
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

/// The picture size the worker was last asked for (`width << 32 | height`), shared with the
/// thread that reads its answers.
pub(super) type AskedSize = Arc<AtomicU64>;

pub(super) fn packed(width: u32, height: u32) -> u64 {
    (u64::from(width) << 32) | u64::from(height)
}

/// The worker's answers, from its protocol pipe: a line each, a picture's bytes after its
/// line. Anything else (a picture of another size than asked, a payload that is not its
/// JSON, a line of no reply) is a protocol error, the last answer read: after it the
/// stream cannot be trusted to be in step.
pub(super) fn read_replies(
    stdout: impl std::io::Read,
    asked: AskedSize,
    send: mpsc::Sender<Reply>,
) {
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
