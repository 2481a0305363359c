//! How both binaries end: the error on one line and the exit code (included by each
//! binary with `#[path]`; the library returns errors and never formats an exit).

/// Exit status of a binary whose command failed on its input (clap's usage errors use
/// the same code).
pub const ERROR_EXIT: u8 = 2;

/// The exit of a binary's `main`: nothing on success; on failure `error: MESSAGE: CAUSE...`
/// on stderr and [`ERROR_EXIT`]. The error is printed here rather than returned from
/// `main` because anyhow prints a returned error with its backtrace whenever
/// RUST_BACKTRACE is set, which buries the message of an ordinary input error. Causes
/// that a message already quotes are not repeated.
pub fn exit_status(result: anyhow::Result<()>) -> std::process::ExitCode {
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", error_message(&e));
            std::process::ExitCode::from(ERROR_EXIT)
        }
    }
}

/// The error and its causes on one line, each cause once.
pub fn error_message(error: &anyhow::Error) -> String {
    let mut message = error.to_string();
    for cause in error.chain().skip(1) {
        let cause = cause.to_string();
        if !message.contains(&cause) {
            message = format!("{message}: {cause}");
        }
    }
    message
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    #[test]
    fn causes_are_joined_once() {
        let io = std::io::Error::from_raw_os_error(17);
        let quoted = format!("creating out/a: {io}");
        let inner: anyhow::Result<()> = Err(io).context(quoted);
        let e = inner.context("writing the outputs").unwrap_err();
        assert_eq!(
            error_message(&e),
            "writing the outputs: creating out/a: File exists (os error 17)"
        );
    }
}
