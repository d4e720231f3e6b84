//! The `ikchain` binary: parse the flags, run the command, and map every failure to one
//! exit-code policy (0 ok, 1 failed while running, 2 bad input, 130 interrupted). The commands
//! live in `cli/`, one file each.

mod cli;

use std::process::ExitCode;

use clap::Parser;

use cli::{Cli, Failure};

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // clap prints help and version to stdout (exit 0), usage errors to stderr (exit 2).
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match cli::run(cli) {
        Ok(()) | Err(Failure::StdoutClosed) => ExitCode::SUCCESS,
        Err(Failure::Interrupted) => {
            eprintln!("ikchain: interrupted; nothing was written");
            ExitCode::from(130)
        }
        Err(Failure::Input(e)) => {
            eprintln!("ikchain: error: {e:#}");
            ExitCode::from(2)
        }
        Err(Failure::Runtime(e)) => {
            eprintln!("ikchain: error: {e:#}");
            ExitCode::from(1)
        }
    }
}
