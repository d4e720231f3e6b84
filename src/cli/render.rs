//! `ikchain render`: a script replayed headless into frames, a GIF, an APNG or a video.

use super::flags::RenderArgs;
use super::{Failure, export_failure, input};

pub(super) fn render(args: RenderArgs) -> Result<(), Failure> {
    use ikchain::export::{RenderOptions, render_script};
    use std::io::IsTerminal;
    let mut script = ikchain::script::read_script(&args.script).map_err(input)?;
    args.world.set_on(&mut script.body);
    script.solver = args.world.overlay(script.solver);
    let params = script.solver.params().map_err(input)?;
    script.body.check_free(params.clearance).map_err(input)?;
    // Ctrl-C and SIGTERM stop the render between frames; its temporaries are removed.
    super::stop_on_signals();
    let opts = RenderOptions {
        output: args.output.clone(),
        format: args.format.map(Into::into),
        size: args.size,
        fps: args.fps,
        frames: args.frames,
        trace: args.trace.clone(),
        hud: !args.no_hud,
        force: args.force,
    };
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(0);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} frames  {elapsed} elapsed, eta {eta}",
            )
            .expect("valid template"),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let result = render_script(&script, &opts, |done, total| {
        bar.set_length(total);
        bar.set_position(done);
    });
    bar.finish_and_clear();
    match result {
        Ok(summary) => {
            eprintln!("ikchain: wrote {}: {summary}", args.output.display());
            Ok(())
        }
        Err(e) => Err(export_failure(e)),
    }
}
