//! The binary's own modules: the flags (clap) in `flags.rs`, their settings, one file per
//! command, the `--iterations` file, and the failures that `main`'s exit policy maps.

mod bench;
mod bench_args;
mod enums;
mod flags;
mod iterations;
mod iterations_json;
mod render;
mod settings;
mod solve;
mod window;
mod world;

use std::io::Write;

use anyhow::anyhow;

pub(crate) use flags::Cli;
use flags::Command;

/// Why the program stops early.
pub(crate) enum Failure {
    /// The user's input is wrong (exit 2).
    Input(anyhow::Error),
    /// Something failed while doing valid work (exit 1).
    Runtime(anyhow::Error),
    /// Ctrl-C or SIGTERM stopped a render; its temporaries are gone (exit 130).
    Interrupted,
    /// The reader of stdout went away (`ikchain solve ... | head -1`): stop quietly (exit 0).
    StdoutClosed,
}

/// A failure writing to stdout: a closed pipe ends the program quietly.
pub(crate) fn stdout_error(e: std::io::Error) -> Failure {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        Failure::StdoutClosed
    } else {
        Failure::Runtime(anyhow!("writing to stdout: {e}"))
    }
}

/// One JSON object and a newline to stdout; a closed pipe ends the program quietly.
pub(crate) fn json_line(
    out: &mut impl Write,
    value: &impl serde::Serialize,
) -> Result<(), Failure> {
    serde_json::to_writer(&mut *out, value)
        .map_err(|e| match e.io_error_kind() {
            Some(kind) => stdout_error(kind.into()),
            None => Failure::Runtime(e.into()),
        })
        .and_then(|()| writeln!(out).map_err(stdout_error))
}

/// Ctrl-C and SIGTERM: the command stops at its next frame or solve, removes its temporaries
/// and exits 130. One whose main thread is inside a long solve cannot get there in time, so
/// after half a second the handler removes the temporaries itself and exits.
pub(crate) fn stop_on_signals() {
    let _ = ctrlc::set_handler(|| {
        ikchain::export::interrupt();
        std::thread::sleep(std::time::Duration::from_millis(500));
        ikchain::export::remove_live_temporaries();
        eprintln!("ikchain: interrupted; nothing was written");
        std::process::exit(130);
    });
}

pub(crate) fn input(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Input(e.into())
}

/// An export's failure in the command line's words: the library names its options, the
/// binary names its flags; bad input exits 2, the rest 1.
pub(crate) fn export_failure(e: ikchain::Error) -> Failure {
    use ikchain::Error as E;
    match e {
        E::RenderOption { option, message } => input(anyhow!("--{option}: {message}")),
        E::Exists(p) => input(anyhow!(
            "{} exists; use --force to overwrite it",
            p.display()
        )),
        E::NotEmpty(p) => input(anyhow!(
            "{} is not empty; use --force to write frames into it",
            p.display()
        )),
        E::Appeared(p) => Failure::Runtime(anyhow!(
            "{} appeared while rendering; it was not replaced (use --force to overwrite)",
            p.display()
        )),
        E::Interrupted => Failure::Interrupted,
        e if e.is_bad_input() => input(anyhow!(e)),
        e => Failure::Runtime(anyhow!(e)),
    }
}

pub(crate) fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Some(Command::Solve(args)) => solve::solve(args),
        Some(Command::Render(args)) => render::render(args),
        Some(Command::Window(args)) => window::window(args),
        Some(Command::Bench(args)) => bench::bench(args),
        None => window::window(cli.window),
    }
}
