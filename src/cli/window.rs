//! `ikchain window` (and no command): the window's settings, a chain's or a skeleton's, and
//! the window run.

use anyhow::anyhow;
use ikchain::app::AppConfig;

use super::flags::WindowArgs;
use super::settings::merged;
use super::{Failure, input};

/// The window's starting configuration: a skeleton's when `--skeleton FILE` is given or
/// `--chain FILE` holds `[skeleton]`, else a chain's (its base defaults to the canvas centre).
pub(super) fn app_config(args: &WindowArgs) -> Result<AppConfig, Failure> {
    let mut config = match skeleton_config(args)? {
        Some(config) => config,
        None => {
            let (cs, ss) = merged(&args.chain, &args.solver)?;
            AppConfig::from_settings(
                cs,
                &ss,
                args.size.unwrap_or(DEFAULT_SIZE),
                args.out_dir.clone().unwrap_or_else(|| ".".into()),
                !args.no_hud,
                args.compare,
            )
            .map_err(input)?
        }
    };
    super::settings::set_poles(&mut config.body, &args.pole)?;
    super::settings::set_rest(&mut config.body, args.chain.rest.as_deref())?;
    super::settings::warn_soft_limits(config.kind, &config.params);
    config
        .body
        .check_free(config.params.clearance)
        .map_err(input)?;
    Ok(config)
}

/// The window's size without `--size`.
const DEFAULT_SIZE: (u32, u32) = (1280, 720);

/// The largest window the fit below makes (minifb cannot tell the screen's size; this is a
/// 4K screen's).
const MAX_FIT: (u32, u32) = (3840, 2160);

/// `size`, grown to the right and down (window pixels stay the app's, 1:1) until the body's
/// base and everything it can reach (with a margin) fit, up to [`MAX_FIT`].
fn fitting(size: (u32, u32), body: &ikchain::Skeleton) -> (u32, u32) {
    const MARGIN: f64 = 10.0;
    let far = body.base() + ikchain::DVec2::splat(body.reach() + MARGIN);
    let grow = |now: u32, need: f64, max: u32| {
        if need.is_finite() && need > now as f64 {
            (need.ceil().min(max as f64) as u32).max(now)
        } else {
            now
        }
    };
    (
        grow(size.0, far.x, MAX_FIT.0),
        grow(size.1, far.y, MAX_FIT.1),
    )
}

/// The window's skeleton, when `--skeleton FILE` is given or `--chain FILE` holds `[skeleton]`.
fn skeleton_config(args: &WindowArgs) -> Result<Option<AppConfig>, Failure> {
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
    let default = args.size.unwrap_or(DEFAULT_SIZE);
    let centre = ikchain::DVec2::new(default.0 as f64 / 2.0, default.1 as f64 / 2.0);
    let (skeleton, file_solver, file_canvas) =
        read_skeleton_anywhere(&path, centre).map_err(input)?;
    // --size wins; then the script's [canvas]; else the default, grown to hold the body.
    let canvas = match (args.size, file_canvas) {
        (Some(size), _) => size,
        (None, Some(size)) => size,
        (None, None) => fitting(default, &skeleton),
    };
    let ss = (args.chain.world).overlay(file_solver.overlaid(args.solver.settings()));
    let params = ss.params().map_err(input)?;
    let mut skeleton = skeleton;
    args.chain.world.set_on(&mut skeleton);
    Ok(Some(AppConfig {
        effectors: skeleton.effector_list(),
        body: skeleton,
        kind: ss.kind(),
        params,
        canvas,
        out_dir: args.out_dir.clone().unwrap_or_else(|| ".".into()),
        style: ikchain::Style {
            hud: !args.no_hud,
            plot: !args.no_hud,
            ..ikchain::Style::default()
        },
        compare: args.compare || ss.compare(),
    }))
}

#[cfg(feature = "window")]
pub(super) fn window(args: WindowArgs) -> Result<(), Failure> {
    let config = app_config(&args)?;
    if !config.out_dir.is_dir() {
        return Err(input(anyhow!(
            "--out-dir {}: not a folder",
            config.out_dir.display()
        )));
    }
    match ikchain::window::run(config, |m| eprintln!("ikchain: {m}")) {
        Ok(Some(Err(e))) => Err(Failure::Runtime(anyhow!(
            "saving the recording failed: {e}"
        ))),
        Ok(_) => Ok(()),
        Err(e) => Err(Failure::Runtime(anyhow!(e))),
    }
}

#[cfg(not(feature = "window"))]
pub(super) fn window(args: WindowArgs) -> Result<(), Failure> {
    let _ = app_config(&args)?;
    Err(input(anyhow!(
        "this ikchain was built without the `window` feature; use `ikchain render` or `ikchain solve`"
    )))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ikchain::{BoneSpec, DVec2, Skeleton};

    fn body(base: DVec2, length: f64) -> Skeleton {
        Skeleton::new(base, vec![BoneSpec::new("a", None, length, 0.0)], None).unwrap()
    }

    /// Without `--size` or `[canvas]`, a body that would not fit the default window gets one
    /// grown right and down to hold its base and reach (with the margin), up to the cap.
    #[test]
    fn the_window_grows_to_hold_the_body() {
        assert_eq!(
            fitting(DEFAULT_SIZE, &body(DVec2::new(640.0, 360.0), 200.0)),
            DEFAULT_SIZE
        );
        assert_eq!(
            fitting(DEFAULT_SIZE, &body(DVec2::new(1200.0, 700.0), 200.0)),
            (1410, 910)
        );
        assert_eq!(
            fitting(DEFAULT_SIZE, &body(DVec2::new(100.0, 790.0), 50.0)),
            (1280, 850)
        );
        assert_eq!(
            fitting(DEFAULT_SIZE, &body(DVec2::new(5000.0, 5000.0), 10.0)),
            MAX_FIT
        );
    }
}
