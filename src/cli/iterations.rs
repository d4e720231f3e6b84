//! The `--iterations FILE.jsonl` file of `ikchain solve`: written beside, landed at the end.

use std::io::Write;
use std::sync::{Arc, Mutex};

use anyhow::anyhow;
use ikchain::SolverKind;

use super::flags::SolveArgs;
use super::iterations_json;
use super::{Failure, export_failure, input};

/// A failure creating or landing the `--iterations` file, said with the flag.
pub(super) fn iterations_failure(e: ikchain::Error) -> Failure {
    match export_failure(e) {
        Failure::Input(a) => input(anyhow!("--iterations: {a}")),
        Failure::Runtime(a) => Failure::Runtime(anyhow!("--iterations: {a}")),
        f => f,
    }
}

/// The `--iterations` file being written: a temporary beside it, moved into place when every
/// solve is done (an error on the way leaves no file, and an existing one as it was).
pub(super) struct IterationFile {
    file: ikchain::export::AtomicFile,
    sink: Arc<Mutex<Sink>>,
}

/// What the solver's spill writes into: each iteration a JSON line as it is recorded, so a
/// long solve's trace is never all in memory.
struct Sink {
    out: std::io::BufWriter<std::fs::File>,
    /// The body's bones and effectors (its pose is not read), for the listing, and whether
    /// they are listed by name (a skeleton file's).
    body: ikchain::Skeleton,
    named: bool,
    kind: SolverKind,
    solve: usize,
    /// Iterations of this solve written so far.
    written: usize,
    failed: Option<std::io::Error>,
}

impl IterationFile {
    pub(super) fn create(
        args: &SolveArgs,
        body: &ikchain::Skeleton,
        kind: SolverKind,
    ) -> Result<Option<Self>, Failure> {
        let Some(path) = &args.iterations else {
            return Ok(None);
        };
        // A regular file only: a FIFO would block the solve until a reader came (and a
        // device is never replaced), --force or not, as -o and --trace.
        if let Ok(meta) = std::fs::metadata(path)
            && !meta.is_file()
        {
            return Err(input(anyhow!(
                "--iterations {}: {} (a FIFO, socket or device); give a regular file",
                path.display(),
                if meta.is_dir() {
                    "is a folder"
                } else {
                    "is not a regular file"
                }
            )));
        }
        // Never over an input, nor into the file standard output already writes, --force or
        // not (as `render` refuses -o equal to --trace).
        let inputs = [
            (&args.skeleton, "--skeleton"),
            (&args.targets, "--targets"),
            (&args.chain.chain, "--chain"),
        ];
        for (given, flag) in inputs {
            if let Some(p) = given
                && ikchain::export::same_file(path, p)
            {
                return Err(input(anyhow!(
                    "--iterations {}: that is the {flag} file this solve reads; name another file",
                    path.display()
                )));
            }
        }
        if ikchain::export::is_stdout(path) {
            return Err(input(anyhow!(
                "--iterations {}: standard output already goes to that file; name another file",
                path.display()
            )));
        }
        let (file, f) =
            ikchain::export::AtomicFile::create(path, args.force).map_err(iterations_failure)?;
        Ok(Some(Self {
            file,
            sink: Arc::new(Mutex::new(Sink {
                out: std::io::BufWriter::new(f),
                body: body.clone(),
                named: args.skeleton.is_some(),
                kind,
                solve: 0,
                written: 0,
                failed: None,
            })),
        }))
    }

    /// The spill for the solver: each iteration written as it is recorded.
    pub(super) fn spill(&self) -> ikchain::iterations::Spill {
        let sink = Arc::clone(&self.sink);
        ikchain::iterations::Spill::new(move |it| {
            let Ok(mut s) = sink.lock() else { return };
            if s.failed.is_some() {
                return;
            }
            let v = iterations_json::iteration(
                &iterations_json::Listing::new(&s.body, s.named),
                s.solve,
                s.written + 1,
                s.kind,
                it,
            );
            let Sink { out, .. } = &mut *s;
            let r = serde_json::to_writer(&mut *out, &v)
                .map_err(std::io::Error::from)
                .and_then(|()| writeln!(out));
            s.written += 1;
            if let Err(e) = r {
                s.failed = Some(e);
            }
        })
    }

    /// Solve `k` (from 0) starts: its iterations are numbered from 1. A write that failed
    /// since the last call is the error.
    pub(super) fn solve(&mut self, k: usize) -> Result<(), Failure> {
        let mut s = self.lock()?;
        if let Some(e) = s.failed.take() {
            drop(s);
            return Err(self.failed(e));
        }
        s.solve = k;
        s.written = 0;
        Ok(())
    }

    fn lock(&self) -> Result<std::sync::MutexGuard<'_, Sink>, Failure> {
        self.sink
            .lock()
            .map_err(|_| Failure::Runtime(anyhow!("--iterations: the writer failed")))
    }

    fn failed(&self, e: std::io::Error) -> Failure {
        Failure::Runtime(anyhow!("--iterations {}: {e}", self.file.path().display()))
    }

    pub(super) fn finish(this: Option<Self>) -> Result<(), Failure> {
        let Some(t) = this else {
            return Ok(());
        };
        let mut s = t.lock()?;
        let r = match s.failed.take() {
            Some(e) => Err(e),
            None => s.out.flush().and_then(|()| s.out.get_ref().sync_all()),
        };
        drop(s);
        r.map_err(|e| t.failed(e))?;
        t.file.commit().map_err(iterations_failure)
    }
}
