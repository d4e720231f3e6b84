//! The panel's exports: the controls' one table, each action, the values set by number, the
//! solver's names and the app's state as JSON (what `window.ikchain.state()` returns).

use super::*;

/// The solver's name, into the text (for the page's test).
#[unsafe(no_mangle)]
pub extern "C" fn ik_solver() -> u32 {
    with_page(0, |p| {
        let k = p.app.scene().solver_kind();
        p.text = k.name().as_bytes().to_vec();
        1
    })
}

/// The joints of the chain (the segments), or a skeleton's bones: for the page's test.
#[unsafe(no_mangle)]
pub extern "C" fn ik_joints() -> u32 {
    with_page(0, |p| p.app.scene().body().len() as u32)
}

/// The solvers' `--solver` names, comma-separated, into the text (the page's `select#solver`).
#[unsafe(no_mangle)]
pub extern "C" fn ik_solver_names() -> u32 {
    with_page(0, |p| {
        let names: Vec<&str> = SolverKind::ALL.iter().map(|k| k.name()).collect();
        p.text = names.join(",").into_bytes();
        1
    })
}

/// The app's state as JSON, into the text: what `window.ikchain.state()` returns.
#[unsafe(no_mangle)]
pub extern "C" fn ik_state() -> u32 {
    with_page(0, |p| {
        p.text = state_json(&p.app, p.example.as_deref()).into_bytes();
        1
    })
}

/// `{"solver", "segments", "tolerance", "compare", "example", "size", "target", "base",
/// "angles_deg", "lengths", ..., "target_angle"}` in app pixels and degrees
/// (`target_angle`: the active effector's angle goal, or null; `pole`: its pole, or null;
/// `obstacles`: `[x, y, r]` per circle, `[x1, y1, x2, y2]` per wall; `clearance`: pixels).
fn state_json(app: &App, example: Option<&str>) -> String {
    let list = |v: &mut dyn Iterator<Item = f64>| v.map(num).collect::<Vec<_>>().join(",");
    let scene = app.scene();
    let body = scene.body();
    let (w, h) = app.canvas();
    let (t, b) = (app.target(), body.base());
    let params = scene.params();
    let limits = app.limits_deg();
    let joint = app
        .selected()
        .filter(|&i| i < body.len())
        .map_or("null".to_string(), |i| {
            let j = body.joints()[i];
            let lim = limits
                .get(i)
                .copied()
                .flatten()
                .map_or("null".to_string(), |(a, b)| {
                    format!("[{},{}]", num(a), num(b))
                });
            let slide = j.slide.map_or("null".to_string(), |s| {
                format!("[{},{}]", num(s.min), num(s.max))
            });
            format!(
                "{{\"length\":{},\"limits\":{lim},\"stiffness\":{},\"slide\":{slide}}}",
                num(j.length),
                num(j.stiffness)
            )
        });
    format!(
        "{{\"solver\":\"{}\",\"segments\":{},\"tolerance\":{},\"compare\":{},\"example\":{},\"frame\":{},\
         \"size\":[{w},{h}],\"target\":[{},{}],\"base\":[{},{}],\"angles_deg\":[{}],\"lengths\":[{}],\
         \"mode\":\"{}\",\"limit_mode\":\"{}\",\"probe_deg\":{},\"max_iterations\":{},\"selected\":{},\
         \"joint\":{},\"paused\":{},\"hud\":{},\"landscape\":{},\"recording\":{},\"stepping\":{},\
         \"target_angle\":{},\"pole\":{},\"manipulability\":{},\"obstacles\":[{}],\"clearance\":{}}}",
        scene.solver_kind().name(),
        body.len(),
        num(scene.params().tolerance),
        !app.compare_scenes().is_empty(),
        example.map_or("null".to_string(), |e| format!("{e:?}")),
        app.playing()
            .map_or("null".to_string(), |(_, k)| k.to_string()),
        num(t.x),
        num(t.y),
        num(b.x),
        num(b.y),
        list(&mut body.joints().iter().map(|j| j.angle.to_degrees())),
        list(&mut body.joints().iter().map(|j| j.length)),
        params.mode.name(),
        if params.limits == ikchain::LimitMode::Soft {
            "soft"
        } else {
            "hard"
        },
        num(app.probe_deg()),
        params.max_iterations,
        app.selected().map_or("null".into(), |i| i.to_string()),
        joint,
        app.paused(),
        app.hud_shown(),
        app.landscape_shown(),
        app.recording(),
        app.stepping()
            .map_or("null".into(), |(k, n)| format!("[{k},{n}]")),
        app.active_angle().map_or("null".into(), num),
        app.active_pole()
            .map_or("null".into(), |p| format!("[{},{}]", num(p.x), num(p.y))),
        app.manipulability_shown(),
        obstacles(app.obstacles()),
        num(params.clearance),
    )
}

/// A number as the state writes it (null when not finite).
fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".to_string()
    }
}

/// The obstacles as the state writes them: `[x, y, r]` per circle, `[x1, y1, x2, y2]` per
/// wall.
fn obstacles(list: &[ikchain::Obstacle]) -> String {
    let one = |o: &ikchain::Obstacle| match *o {
        ikchain::Obstacle::Circle { center, radius } => {
            format!("[{},{},{}]", num(center.x), num(center.y), num(radius))
        }
        ikchain::Obstacle::Segment { a, b } => {
            format!("[{},{},{},{}]", num(a.x), num(a.y), num(b.x), num(b.y))
        }
    };
    list.iter().map(one).collect::<Vec<_>>().join(",")
}

/// The clearance, pixels.
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_clearance(px: f64) {
    with_page((), |p| p.app.set_clearance(px))
}

/// The page's controls, from the key bindings' one table (`ikchain::app::BINDINGS`), as JSON
/// into the text: `[{"id", "index", "key", "label", "help"}]`, `index` the binding's (for
/// [`ik_act`]), `label` the control's, `key` and `help` from its help text.
#[unsafe(no_mangle)]
pub extern "C" fn ik_controls() -> u32 {
    with_page(0, |p| {
        let items: Vec<String> = BINDINGS
            .iter()
            .enumerate()
            .filter_map(|(i, (key, shift, _, help, control))| {
                let (id, label) = (*control)?;
                let k = match help.split_once("  ") {
                    Some((k, _)) if !*shift => k.trim().to_string(),
                    _ => format!("{}{}", if *shift { "Shift+" } else { "" }, key_name(*key)),
                };
                Some(format!(
                    "{{\"id\":{id:?},\"index\":{i},\"key\":{k:?},\"label\":{label:?},\"help\":{:?}}}",
                    help.split_once("  ").map_or("", |(_, h)| h.trim())
                ))
            })
            .collect();
        p.text = format!("[{}]", items.join(",")).into_bytes();
        items.len() as u32
    })
}

/// A key as the help names it.
fn key_name(key: Key) -> String {
    match key {
        Key::Char(c) => c.to_ascii_uppercase().to_string(),
        other => format!("{other:?}"),
    }
}

/// Binding `i`'s action, exactly as its key does it.
#[unsafe(no_mangle)]
pub extern "C" fn ik_act(i: u32) {
    with_page((), |p| {
        if let Some(b) = BINDINGS.get(i as usize) {
            p.app.apply(b.2);
        }
    })
}

/// The active effector's angle goal: on (1) at `deg` degrees, or off (0).
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_target_angle(on: u32, deg: f64) {
    with_page((), |p| p.app.set_active_angle((on != 0).then_some(deg)))
}

/// The probe `g`, degrees.
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_probe(deg: f64) {
    with_page((), |p| p.app.set_probe_deg(deg))
}

/// The iteration limit.
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_max_iterations(n: u32) {
    with_page((), |p| p.app.set_max_iterations(n as usize))
}

/// Selects joint `i` (negative: none).
#[unsafe(no_mangle)]
pub extern "C" fn ik_select(i: i32) {
    with_page((), |p| p.app.select(usize::try_from(i).ok()))
}

/// The selected joint's length, pixels.
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_joint_length(px: f64) {
    with_page((), |p| {
        if let Some(i) = p.app.selected() {
            p.app.set_joint_length(i, px)
        }
    })
}

/// The selected joint's limits: on (1) with `min` and `max` in degrees, or off (0).
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_joint_limits(on: u32, min: f64, max: f64) {
    with_page((), |p| {
        if let Some(i) = p.app.selected() {
            p.app.set_joint_limits(i, (on != 0).then_some((min, max)))
        }
    })
}

/// The selected joint's stiffness.
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_joint_stiffness(s: f64) {
    with_page((), |p| {
        if let Some(i) = p.app.selected() {
            p.app.set_joint_stiffness(i, s)
        }
    })
}

/// The solver `SolverKind::ALL[i]`, reached exactly as `V` reaches it.
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_solver(i: u32) {
    with_page((), |p| {
        let Some(&k) = SolverKind::ALL.get(i as usize) else {
            return;
        };
        for _ in 0..SolverKind::ALL.len() {
            if p.app.scene().solver_kind() == k {
                break;
            }
            p.app.apply(Action::NextSolver);
        }
    })
}

/// `n` segments (bones), reached by the actions of `+` and `-` (within what they allow).
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_segments(n: u32) {
    with_page((), |p| {
        let n = n as usize;
        for _ in 0..MAX_LIVE_SEGMENTS {
            let len = p.app.scene().body().len();
            let action = match len.cmp(&n) {
                std::cmp::Ordering::Less => Action::AddSegment,
                std::cmp::Ordering::Greater => Action::RemoveSegment,
                std::cmp::Ordering::Equal => break,
            };
            p.app.apply(action);
            if p.app.scene().body().len() == len {
                break; // at the bound `+` or `-` keeps
            }
        }
    })
}

/// Most segment steps [`ik_set_segments`] takes (the window's `+` stops at 5,000).
const MAX_LIVE_SEGMENTS: usize = 5000;

/// The tolerance `d`, pixels.
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_tolerance(px: f64) {
    with_page((), |p| p.app.set_tolerance(px))
}

/// The comparison mode on (1) or off (0), as `X` toggles it.
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_compare(on: u32) {
    with_page((), |p| {
        if p.app.compare_scenes().is_empty() == (on != 0) {
            p.app.apply(Action::ToggleCompare);
        }
    })
}
