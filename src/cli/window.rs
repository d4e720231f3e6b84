//! `ikchain window` (and no command): the window's settings, a chain's or a skeleton's, and
//! the window run.

use anyhow::anyhow;

use super::flags::WindowArgs;
use super::settings::merged;
use super::{Failure, input};

/// The window's starting configuration (the base defaults to the canvas centre).
pub(super) fn app_config(args: &WindowArgs) -> Result<ikchain::app::AppConfig, Failure> {
    let (cs, ss) = merged(&args.chain, &args.solver)?;
    ikchain::app::AppConfig::from_settings(
        cs,
        &ss,
        args.size.unwrap_or((1280, 720)),
        args.out_dir.clone().unwrap_or_else(|| ".".into()),
        !args.no_hud,
        args.compare,
    )
    .map_err(input)
}

/// The window's skeleton, when `--skeleton FILE` is given or `--chain FILE` holds `[skeleton]`.
pub(super) fn tree_config(args: &WindowArgs) -> Result<Option<ikchain::app::TreeConfig>, Failure> {
    use ikchain::script::skeleton::{has_skeleton_table, read_skeleton_anywhere};
    let path = match (&args.skeleton, &args.chain.chain) {
        (Some(p), _) => p.clone(),
        (None, Some(p)) if has_skeleton_table(p) => p.clone(),
        _ => return Ok(None),
    };
    if let Some(flag) = args.chain.first_given().filter(|f| *f != "--chain") {
        return Err(input(anyhow!(
            "{flag} does not apply to a skeleton (bones, base and limits are in its file)"
        )));
    }
    let canvas = args.size.unwrap_or((1280, 720));
    let centre = ikchain::DVec2::new(canvas.0 as f64 / 2.0, canvas.1 as f64 / 2.0);
    let (skeleton, file_solver) = read_skeleton_anywhere(&path, centre).map_err(input)?;
    let ss = file_solver.overlaid(args.solver.settings());
    let params = ss.params().map_err(input)?;
    Ok(Some(ikchain::app::TreeConfig {
        effectors: skeleton.effector_list(),
        skeleton,
        kind: ss.kind(),
        params,
        canvas,
        out_dir: args.out_dir.clone().unwrap_or_else(|| ".".into()),
        style: ikchain::render::Style {
            hud: !args.no_hud,
            plot: !args.no_hud,
            ..ikchain::render::Style::default()
        },
        compare: args.compare || ss.compare(),
    }))
}

#[cfg(feature = "window")]
pub(super) fn window(args: WindowArgs) -> Result<(), Failure> {
    let say = |m: &str| eprintln!("ikchain: {m}");
    let ran = match tree_config(&args)? {
        Some(config) => {
            out_dir(&config.out_dir)?;
            ikchain::window::run_skeleton(config, say)
        }
        None => {
            let config = app_config(&args)?;
            out_dir(&config.out_dir)?;
            ikchain::window::run(config, say)
        }
    };
    match ran {
        Ok(Some(Err(e))) => Err(Failure::Runtime(anyhow!(
            "saving the recording failed: {e}"
        ))),
        Ok(_) => Ok(()),
        Err(e) => Err(Failure::Runtime(anyhow!(e))),
    }
}

/// Screenshots and recordings need their folder.
#[cfg(feature = "window")]
fn out_dir(dir: &std::path::Path) -> Result<(), Failure> {
    if dir.is_dir() {
        Ok(())
    } else {
        Err(input(anyhow!("--out-dir {}: not a folder", dir.display())))
    }
}

#[cfg(not(feature = "window"))]
pub(super) fn window(args: WindowArgs) -> Result<(), Failure> {
    if tree_config(&args)?.is_none() {
        let _ = app_config(&args)?;
    }
    Err(input(anyhow!(
        "this ikchain was built without the `window` feature; use `ikchain render` or `ikchain solve`"
    )))
}
