//! The headless replay: a script's frames ([`crate::playback`]) into the sink, with the trace
//! beside it; both land together or not at all.

use std::fs;
use std::time::Instant;

use tiny_skia::PixmapMut;

use super::atomic::same_file;
use super::trace::Trace;
use super::{Format, RenderOptions, RenderSummary, check_interrupt};
use crate::Error;
use crate::playback::Playback;
use crate::script::Script;

/// Replays `script` headless and writes its frames as `opts` says. `on_frame` is called after
/// every frame written (for progress bars).
pub fn render_script(
    script: &Script,
    opts: &RenderOptions,
    mut on_frame: impl FnMut(u64, u64),
) -> Result<RenderSummary, Error> {
    let start = Instant::now();
    let format = match opts.format {
        Some(f) => f,
        None => Format::from_path(&opts.output)?,
    };
    let fps = opts.fps.unwrap_or(script.canvas.fps);
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        return Err(Error::RenderOption {
            option: "fps",
            message: format!("must be in (0, 1000] (got {fps})"),
        });
    }
    let mut playback = Playback::new(script, fps, opts.hud, &check_interrupt)?;
    let total = playback.len();
    let (a, b) = match opts.frames {
        None => (0, total),
        Some((a, b)) => {
            if a >= b {
                return Err(Error::RenderOption {
                    option: "frames",
                    message: format!("{a}..{b} is empty (the end is exclusive)"),
                });
            }
            if a >= total {
                return Err(Error::RenderOption {
                    option: "frames",
                    message: format!(
                        "{a}..{b} starts after the last frame ({total} frames at {fps} fps)"
                    ),
                });
            }
            (a, b.min(total))
        }
    };
    let canvas = (script.canvas.width, script.canvas.height);
    let mut size = opts.size.unwrap_or(canvas);
    let max = crate::limits::MAX_SIDE;
    if size.0 == 0 || size.1 == 0 || size.0 > max || size.1 > max {
        return Err(Error::RenderOption {
            option: "size",
            message: format!("{}x{} must be between 1x1 and {max}x{max}", size.0, size.1),
        });
    }
    if matches!(format, Format::Mp4 | Format::Webm) {
        // 4:2:0 video needs even sizes; grow by a pixel (the scene stays centred).
        size = (size.0 + size.0 % 2, size.1 + size.1 % 2);
    }
    let count = b - a;
    if let Some(t) = &opts.trace
        && same_file(t, &opts.output)
    {
        return Err(Error::RenderOption {
            option: "trace",
            message: format!(
                "{} is the output itself; give the trace another name",
                t.display()
            ),
        });
    }
    let mut trace = match &opts.trace {
        Some(p) => Some(Trace::create(
            p,
            playback.scenes()[0].body(),
            (
                playback.scenes().len() > 1,
                script.paths.iter().flatten().any(|p| p.has_angles()),
            ),
            opts.force,
        )?),
        None => None,
    };
    let mut sink = super::open_sink(format, &opts.output, size, fps, (a, count), opts.force)?;
    let len = (size.0 * size.1 * 4) as usize;
    let mut spare: Option<Vec<u8>> = None;
    // The solves a frame needs are stepped in order; each solve's explanation once.
    for o in 0..b {
        check_interrupt()?;
        if let Some(k) = playback.step_to(o)?
            && o >= a
            && let Some(t) = trace.as_mut()
        {
            for scene in playback.scenes() {
                t.write(k, scene)?;
            }
        }
        if o < a {
            continue;
        }
        let mut buf = match spare.take() {
            Some(b) => b,
            None => sink.buffer(len)?,
        };
        {
            let mut pm = PixmapMut::from_bytes(&mut buf, size.0, size.1)
                .ok_or_else(|| Error::Input(format!("bad size {}x{}", size.0, size.1)))?;
            playback.draw(o, &mut pm);
        }
        spare = sink.push(o - a, buf)?;
        on_frame(o - a + 1, count);
    }
    // Both the output and the trace are written in full before either lands: a failure of
    // one (a full disk) leaves nothing under either name.
    let output = sink.finish()?;
    let trace = trace.map(Trace::finish).transpose()?;
    check_interrupt()?;
    let trace_path = trace.as_ref().map(|t| t.path().to_path_buf());
    if let Some(t) = trace {
        t.commit()?;
    }
    if let Err(e) = output.commit() {
        if let Some(p) = trace_path {
            let _ = fs::remove_file(p);
        }
        return Err(e);
    }
    Ok(RenderSummary {
        frames: count,
        seconds: start.elapsed().as_secs_f64(),
        format,
        size,
    })
}
