//! What the page loads: a dropped file, an example (a script plays), a link.

use super::*;

/// Makes room for `len` bytes the page writes in (a dropped file's contents); their address.
#[unsafe(no_mangle)]
pub extern "C" fn ik_inbox(len: usize) -> usize {
    with_page(0, |p| {
        p.inbox = vec![0; len];
        p.inbox.as_ptr() as usize
    })
}

/// The same for the file's name.
#[unsafe(no_mangle)]
pub extern "C" fn ik_inbox_name(len: usize) -> usize {
    with_page(0, |p| {
        p.inbox_name = vec![0; len];
        p.inbox_name.as_ptr() as usize
    })
}

/// Loads the file in the inbox: a chain file (`[chain]`, `[solver]`), a script (its chain and
/// solver), or a skeleton file (`[skeleton]`). 1 on success; 0 with the error (the command
/// line's words: file, line, column, field) as the text ([`ik_text`], [`ik_text_len`]).
#[unsafe(no_mangle)]
pub extern "C" fn ik_load() -> u32 {
    with_page(0, |p| match load(p) {
        Ok(()) => 1,
        Err(e) => {
            p.text = e.into_bytes();
            0
        }
    })
}

fn load(p: &mut Page) -> Result<(), String> {
    let name = String::from_utf8_lossy(&p.inbox_name).into_owned();
    let text = std::str::from_utf8(&p.inbox)
        .map_err(|e| format!("{name}: not UTF-8 text ({e})"))?
        .to_string();
    load_text(p, &name, &text)?;
    p.example = None;
    Ok(())
}

/// Loads a file's text: a chain file, a skeleton file, or a script, which then plays on its
/// own canvas (the page's size follows it).
fn load_text(p: &mut Page, name: &str, text: &str) -> Result<(), String> {
    let path = Path::new(name);
    let src = Source { path, text };
    let size = p.size;
    use ikchain::script::{FileKind, kind_of};
    match kind_of(text) {
        FileKind::Skeleton => {
            let (sk, ss) =
                ikchain::script::skeleton::parse_skeleton_file(&src).map_err(|e| e.to_string())?;
            *p.app = skeleton_app(sk, ss, size)?;
        }
        FileKind::Script { .. } => {
            let script = ikchain::script::parse_script(&src).map_err(|e| e.to_string())?;
            let c = script.canvas;
            let size = (c.width, c.height);
            if c.width == 0
                || c.height == 0
                || c.width > ikchain::MAX_SIDE
                || c.height > ikchain::MAX_SIDE
            {
                return Err(format!(
                    "{name}: [canvas] {}x{} is out of range",
                    c.width, c.height
                ));
            }
            // The body as `ikchain render` builds it (a chain's base as the script says).
            let mut app = skeleton_app(script.body.clone(), script.solver.clone(), size)?;
            app.play(script, name).map_err(|e| e.to_string())?;
            *p.app = app;
            p.set_size(size);
        }
        FileKind::Chain => {
            let (cs, ss) = parse_chain_file(&src).map_err(|e| e.to_string())?;
            *p.app = chain_app(cs, ss, size)?;
        }
    }
    p.messages.push(format!("loaded {name}"));
    Ok(())
}

/// The examples' names (below `examples/`), one per line, into the text; how many.
#[unsafe(no_mangle)]
pub extern "C" fn ik_examples() -> u32 {
    with_page(0, |p| {
        let names: Vec<&str> = EXAMPLES.iter().map(|(n, _)| *n).collect();
        p.text = names.join("\n").into_bytes();
        EXAMPLES.len() as u32
    })
}

/// Loads example `i` (a script plays); 1 on success, 0 with the error as the text.
#[unsafe(no_mangle)]
pub extern "C" fn ik_load_example(i: u32) -> u32 {
    with_page(0, |p| {
        let Some(&(name, text)) = EXAMPLES.get(i as usize) else {
            p.text = format!("there is no example {i}").into_bytes();
            return 0;
        };
        match load_text(p, name, text) {
            Ok(()) => {
                p.example = Some(name.to_string());
                1
            }
            Err(e) => {
                p.text = e.into_bytes();
                0
            }
        }
    })
}

/// Leaves the example: its play stops, the targets follow the pointer again.
#[unsafe(no_mangle)]
pub extern "C" fn ik_leave_example() {
    with_page((), |p| {
        p.app.stop_playing();
        p.example = None;
    })
}

/// The link that reproduces the scene (`ik1.` and its record), into the text: what "Copy
/// link" puts after the page's `#`.
#[unsafe(no_mangle)]
pub extern "C" fn ik_link() -> u32 {
    with_page(0, |p| {
        p.text = p.app.link().into_bytes();
        1
    })
}

/// Opens the link in the inbox (a URL fragment without its `#`): the example it names loaded
/// or its body built, then its scene put in place, paused. 1 on success; 0 with the reason as
/// the text, and the page's default chain.
#[unsafe(no_mangle)]
pub extern "C" fn ik_open_link() -> u32 {
    with_page(0, |p| match open_link(p) {
        Ok(()) => 1,
        Err(e) => {
            if let Ok(app) = default_app(p.size) {
                *p.app = app;
            }
            p.example = None;
            p.text = e.into_bytes();
            0
        }
    })
}

fn open_link(p: &mut Page) -> Result<(), String> {
    let text =
        std::str::from_utf8(&p.inbox).map_err(|_| "the link is not UTF-8 text".to_string())?;
    let link = Link::parse(text).map_err(|e| e.to_string())?;
    let size = link.canvas();
    match link.example() {
        Some((name, _)) => {
            let &(name, example) = EXAMPLES
                .iter()
                .find(|(n, _)| *n == name)
                .ok_or_else(|| format!("the link's example {name:?} is not on this page"))?;
            load_text(p, name, example)?;
            p.example = Some(name.to_string());
        }
        None => {
            let body = link
                .body()
                .map_err(|e| e.to_string())?
                .ok_or_else(|| "the link is damaged: it holds no body".to_string())?;
            *p.app = skeleton_app(body, SolverSettings::default(), size)?;
            p.example = None;
        }
    }
    p.app.open_link(&link).map_err(|e| e.to_string())?;
    p.messages.clear();
    p.set_size(size);
    Ok(())
}
