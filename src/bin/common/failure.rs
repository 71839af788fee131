//! What both binaries end with: an error and the exit status it calls for (2 for bad input,
//! 1 for anything else), included by each binary's `main.rs` (`#[path]`: a folder without a
//! `main.rs` is not a binary of its own).

use std::process::ExitCode;

/// An error with the exit status it calls for.
pub struct Failure {
    pub error: anyhow::Error,
    pub bad_input: bool,
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(e: E) -> Self {
        let error = e.into();
        let bad_input = gouraud::is_bad_input_chain(error.chain());
        Failure { error, bad_input }
    }
}

impl Failure {
    /// Prints the error with its causes as `PROGRAM: error: ...` and returns its exit status.
    pub fn report(self, program: &str) -> ExitCode {
        eprintln!("{program}: error: {:#}", self.error);
        ExitCode::from(if self.bad_input { 2 } else { 1 })
    }
}

/// Bad input: `message`, exit status 2.
pub fn bad_input(message: impl std::fmt::Display) -> Failure {
    Failure {
        error: anyhow::anyhow!("{message}"),
        bad_input: true,
    }
}
