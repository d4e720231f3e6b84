//! The minifb window: glue only. It reads the mouse and keys into [`Input`], lets the [`App`]
//! update and draw into a pixmap, converts the pixmap to minifb's 0RGB buffer and shows it,
//! at 60 frames per second (minifb sleeps between frames, so an idle window does not burn a core).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use glam::DVec2;
use minifb::{Key as MKey, KeyRepeat, MouseButton, MouseMode, Window, WindowOptions};

use crate::Error;
use crate::app::{App, AppConfig, FPS, Input, Key, SaveResult};
use crate::render::to_0rgb;

fn map_key(k: MKey) -> Option<Key> {
    Some(match k {
        MKey::Equal => Key::Char('='),
        MKey::NumPadPlus => Key::Char('+'),
        MKey::Minus | MKey::NumPadMinus => Key::Char('-'),
        MKey::LeftBracket => Key::Char('['),
        MKey::RightBracket => Key::Char(']'),
        MKey::Period => Key::Char('.'),
        MKey::Comma => Key::Char(','),
        MKey::Tab => Key::Tab,
        MKey::Up => Key::Up,
        MKey::Down => Key::Down,
        MKey::Left => Key::Left,
        MKey::Right => Key::Right,
        MKey::Space => Key::Space,
        MKey::Escape => Key::Escape,
        MKey::F1 => Key::F1,
        MKey::A => Key::Char('a'),
        MKey::B => Key::Char('b'),
        MKey::C => Key::Char('c'),
        MKey::D => Key::Char('d'),
        MKey::E => Key::Char('e'),
        MKey::F => Key::Char('f'),
        MKey::G => Key::Char('g'),
        MKey::H => Key::Char('h'),
        MKey::I => Key::Char('i'),
        MKey::J => Key::Char('j'),
        MKey::K => Key::Char('k'),
        MKey::L => Key::Char('l'),
        MKey::M => Key::Char('m'),
        MKey::N => Key::Char('n'),
        MKey::O => Key::Char('o'),
        MKey::P => Key::Char('p'),
        MKey::Q => Key::Char('q'),
        MKey::R => Key::Char('r'),
        MKey::S => Key::Char('s'),
        MKey::T => Key::Char('t'),
        MKey::U => Key::Char('u'),
        MKey::V => Key::Char('v'),
        MKey::W => Key::Char('w'),
        MKey::X => Key::Char('x'),
        MKey::Y => Key::Char('y'),
        MKey::Z => Key::Char('z'),
        MKey::Key1 | MKey::NumPad1 => Key::Char('1'),
        MKey::Key2 | MKey::NumPad2 => Key::Char('2'),
        MKey::Key3 | MKey::NumPad3 => Key::Char('3'),
        MKey::Key4 | MKey::NumPad4 => Key::Char('4'),
        MKey::Key5 | MKey::NumPad5 => Key::Char('5'),
        MKey::Key6 | MKey::NumPad6 => Key::Char('6'),
        MKey::Key7 | MKey::NumPad7 => Key::Char('7'),
        MKey::Key8 | MKey::NumPad8 => Key::Char('8'),
        MKey::Key9 | MKey::NumPad9 => Key::Char('9'),
        MKey::Backspace => Key::Backspace,
        MKey::Delete => Key::Delete,
        _ => return None,
    })
}

/// Opens the window on the app's body (a chain or a skeleton) and runs until Esc or the
/// window closes; a running recording is saved on the way out (its result is returned). What
/// the app says (saved files, modes, failures) goes to `log`, for the shell to print.
pub fn run(config: AppConfig, mut log: impl FnMut(&str)) -> Result<Option<SaveResult>, Error> {
    let (w, h) = config.canvas;
    let mut app = App::new(config).with_files(Box::new(crate::export::Folder));
    let mut window = Window::new(
        "ikchain - H for help",
        w as usize,
        h as usize,
        WindowOptions::default(),
    )
    .map_err(|e| Error::WindowOpen(e.to_string()))?;
    window.set_target_fps(FPS as usize);
    // Ctrl-C or SIGTERM in the terminal ends the loop like closing the window, so a running
    // recording is saved (a handler may already be set when run twice in one process).
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = Arc::clone(&interrupted);
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    }
    let mut rgba = vec![0u8; (w * h * 4) as usize];
    let mut frame = vec![0u32; (w * h) as usize];
    app.set_clock(seconds);
    let mut result = Ok(());
    let mut since_draw = 0u32;
    while window.is_open() && !app.quit_requested() && !interrupted.load(Ordering::SeqCst) {
        let shift = window.is_key_down(MKey::LeftShift) || window.is_key_down(MKey::RightShift);
        let input = Input {
            mouse: window
                .get_mouse_pos(MouseMode::Discard)
                .map(|(x, y)| DVec2::new(x as f64, y as f64)),
            left: window.get_mouse_down(MouseButton::Left),
            right: window.get_mouse_down(MouseButton::Right),
            shift,
            keys: window
                .get_keys_pressed(KeyRepeat::Yes)
                .into_iter()
                .filter_map(map_key)
                .collect(),
            wheel: window
                .get_scroll_wheel()
                .map_or(0.0, |(_, y)| f64::from(y.signum())),
            time: seconds(),
        };
        app.update(&input);
        for m in app.take_log() {
            log(&m);
        }
        // Idle (nothing moved): keep the picture, only refresh the timings twice a second.
        if app.idle() && since_draw < 30 {
            since_draw += 1;
            window.update();
        } else {
            since_draw = 0;
            {
                let mut pm =
                    tiny_skia::PixmapMut::from_bytes(&mut rgba, w, h).expect("canvas size");
                app.draw(&mut pm);
            }
            to_0rgb(&rgba, &mut frame);
            if let Err(e) = window.update_with_buffer(&frame, w as usize, h as usize) {
                result = Err(Error::WindowUpdate(e.to_string()));
                break;
            }
        }
    }
    let saved = app.shutdown();
    for m in app.take_log() {
        log(&m);
    }
    result.map(|()| saved)
}

/// Seconds since the first call: the window's clock, handed to the app (which reads none).
fn seconds() -> f64 {
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    // Never 0, which means "no time" to the app.
    1.0 + START.get_or_init(Instant::now).elapsed().as_secs_f64()
}
