//! ikchain in a web page: the same [`App`] (a chain's or, for a skeleton file, a skeleton's)
//! and the same renderer as the window, compiled to `wasm32-unknown-unknown`, behind a few raw `extern "C"`
//! exports that `static/ikchain.js` calls every animation frame. No bindgen, no bundler: the
//! page passes plain numbers in, and reads the pixels, texts and downloads straight out of
//! the module's memory at the addresses these functions return.
//!
//! The page's clock arrives twice, as the app wants it: each frame's `time` (from
//! `requestAnimationFrame`) in [`Input`], and `performance.now()` imported as `env.now` for
//! the solve's timing.

use std::cell::RefCell;
use std::path::Path;

use ikchain::DVec2;
use ikchain::SolverKind;
use ikchain::app::{Action, App, AppConfig, BINDINGS, Download, Input, Key, Link};
use ikchain::gif_core::GifInMemory;
use ikchain::playback::Playback;
use ikchain::settings::{ChainSettings, SolverSettings, Source, parse_chain_file};

#[cfg(target_arch = "wasm32")]
#[link(wasm_import_module = "env")]
unsafe extern "C" {
    /// `performance.now()` in milliseconds.
    fn now() -> f64;
}

/// Seconds on the page's clock.
#[cfg(target_arch = "wasm32")]
fn clock() -> f64 {
    // SAFETY: `env.now` is the page's `() => performance.now()`: no arguments, a number back.
    unsafe { now() / 1000.0 }
}

#[cfg(not(target_arch = "wasm32"))]
fn clock() -> f64 {
    0.0
}

/// Everything the page holds between calls.
struct Page {
    /// The app (a dropped file starts a new one).
    app: Box<App>,
    /// The app's canvas, app pixels.
    size: (u32, u32),
    /// The frame's output, device pixels (see [`ik_set_output`]); `None`: the app's size.
    out: Option<(u32, u32)>,
    /// The pixels: a frame's at the output size, the scene layer's at the app's.
    rgba: Vec<u8>,
    keys: Vec<Key>,
    /// Mouse-wheel notches since the last frame.
    wheel: f64,
    /// Bytes the page writes in (a dropped file), and its name.
    inbox: Vec<u8>,
    inbox_name: Vec<u8>,
    /// The last text handed out (a message, an error, a download's name).
    text: Vec<u8>,
    downloads: Vec<Download>,
    messages: Vec<String>,
    /// The example chosen in the menu (its name below `examples/`), until another file.
    example: Option<String>,
    /// The page's clock resolution, µs (see [`ik_set_clock_resolution`]).
    clock_us: f64,
    /// The last recording the app handed out (a script), for "GIF" without an example.
    last_recording: Option<(String, String)>,
    /// The GIF being rendered.
    gif: Option<GifJob>,
    /// The bench's median traces handed in for the plot, per solver.
    bench_traces: Vec<(SolverKind, Vec<f64>)>,
    /// The bench plot's pixels.
    plot_rgba: Vec<u8>,
}

mod bench;
mod controls;
mod files;
mod gif;

use gif::GifJob;

/// Every file under `examples/`, built in by `build.rs`.
mod examples {
    include!(concat!(env!("OUT_DIR"), "/examples.rs"));
}
use examples::EXAMPLES;

thread_local! {
    static PAGE: RefCell<Option<Page>> = const { RefCell::new(None) };
}

fn with_page<T>(default: T, f: impl FnOnce(&mut Page) -> T) -> T {
    PAGE.with(|p| p.borrow_mut().as_mut().map_or(default, f))
}

/// The window's default: 5 segments of 100 px, the base at the canvas's centre.
fn default_app(size: (u32, u32)) -> Result<App, String> {
    chain_app(ChainSettings::default(), SolverSettings::default(), size)
}

fn chain_app(cs: ChainSettings, ss: SolverSettings, size: (u32, u32)) -> Result<App, String> {
    let config = AppConfig::from_settings(cs, &ss, size, ".".into(), true, false)
        .map_err(|e| e.to_string())?;
    Ok(page_app(config))
}

/// The app as the page runs it: downloads instead of files, the page's clock, no quitting.
fn page_app(config: AppConfig) -> App {
    let mut app = App::new(config);
    app.set_clock(clock);
    app.set_quits(false);
    app
}

fn skeleton_app(
    skeleton: ikchain::Skeleton,
    ss: SolverSettings,
    size: (u32, u32),
) -> Result<App, String> {
    let params = ss.params().map_err(|e| e.to_string())?;
    Ok(page_app(AppConfig {
        body: skeleton,
        effectors: None,
        kind: ss.kind(),
        params,
        canvas: size,
        out_dir: ".".into(),
        style: ikchain::Style::default(),
        compare: ss.compare(),
    }))
}

/// Starts the page's app on a canvas of `w` x `h` pixels (the window's default chain);
/// 1 when it runs, 0 for a size out of range.
#[unsafe(no_mangle)]
pub extern "C" fn ik_start(w: u32, h: u32) -> u32 {
    let max = ikchain::MAX_SIDE;
    if w == 0 || h == 0 || w > max || h > max {
        return 0;
    }
    let Ok(app) = default_app((w, h)) else {
        return 0;
    };
    PAGE.with(|p| {
        *p.borrow_mut() = Some(Page {
            app: Box::new(app),
            size: (w, h),
            out: None,
            rgba: vec![0; (w * h * 4) as usize],
            keys: Vec::new(),
            wheel: 0.0,
            inbox: Vec::new(),
            inbox_name: Vec::new(),
            text: Vec::new(),
            downloads: Vec::new(),
            messages: Vec::new(),
            example: None,
            clock_us: 0.0,
            last_recording: None,
            gif: None,
            bench_traces: Vec::new(),
            plot_rgba: Vec::new(),
        })
    });
    1
}

/// The key with the page's code (see `static/ikchain.js`): 1 Tab, 2-5 the arrows (up, down,
/// left, right), 6 Space, 7 Escape, 8 F1, 9 Backspace, 10 Delete; 256 + a character's code point for a
/// printable key (lowercase).
fn key_of(code: u32) -> Option<Key> {
    Some(match code {
        1 => Key::Tab,
        2 => Key::Up,
        3 => Key::Down,
        4 => Key::Left,
        5 => Key::Right,
        6 => Key::Space,
        7 => Key::Escape,
        8 => Key::F1,
        9 => Key::Backspace,
        10 => Key::Delete,
        c if c >= 256 => Key::Char(char::from_u32(c - 256)?.to_ascii_lowercase()),
        _ => return None,
    })
}

/// A turn of the mouse wheel over the canvas, in notches (positive: away from the user); it
/// reaches the app with the next frame.
#[unsafe(no_mangle)]
pub extern "C" fn ik_wheel(notches: f64) {
    with_page((), |p| {
        if notches.is_finite() {
            p.wheel += notches.signum();
        }
    })
}

/// A key pressed since the last frame (it reaches the app with the next frame).
#[unsafe(no_mangle)]
pub extern "C" fn ik_key(code: u32) {
    with_page((), |p| {
        if let Some(k) = key_of(code) {
            p.keys.push(k);
        }
    })
}

/// One frame: the pointer at `(x, y)` in canvas pixels (`inside` 0 when it left the canvas),
/// the buttons (bit 0 left, bit 1 right), Shift, the frame's time in seconds; the app updates
/// and draws the whole picture (with the live panel). Returns bit 0: the app asked to quit,
/// bit 1: downloads are waiting, bit 2: messages are waiting.
#[unsafe(no_mangle)]
pub extern "C" fn ik_frame(
    x: f64,
    y: f64,
    inside: u32,
    buttons: u32,
    shift: u32,
    time: f64,
) -> u32 {
    with_page(0, |p| {
        let input = Input {
            mouse: (inside != 0 && x.is_finite() && y.is_finite()).then(|| DVec2::new(x, y)),
            left: buttons & 1 != 0,
            right: buttons & 2 != 0,
            shift: shift != 0,
            keys: std::mem::take(&mut p.keys),
            wheel: std::mem::take(&mut p.wheel),
            time,
        };
        let (w, h) = p.out.unwrap_or(p.size);
        let a = &mut p.app;
        a.set_clock_resolution(p.clock_us);
        a.update(&input);
        if let Some(mut pm) = tiny_skia_pixmap(&mut p.rgba, w, h) {
            a.draw(&mut pm);
        }
        for d in a.take_downloads() {
            if d.name.ends_with(".toml") {
                p.last_recording = Some((
                    d.name.clone(),
                    String::from_utf8_lossy(&d.bytes).into_owned(),
                ));
            }
            p.downloads.push(d);
        }
        p.messages.extend(a.take_log());
        let quit = a.quit_requested();
        quit as u32
            | ((!p.downloads.is_empty()) as u32) << 1
            | ((!p.messages.is_empty()) as u32) << 2
    })
}

/// Draws only the scene layer (what `ikchain render` draws; no live panel) into the pixels at
/// the app's own size: what the page's test compares with the native app.
#[unsafe(no_mangle)]
pub extern "C" fn ik_draw_scene() {
    with_page((), |p| {
        let (w, h) = p.size;
        if let Some(mut pm) = tiny_skia_pixmap(&mut p.rgba, w, h) {
            p.app.draw_scene(&mut pm);
        }
    })
}

/// The first `w * h` pixels of `rgba` (grown to hold them) as a pixmap.
fn tiny_skia_pixmap(rgba: &mut Vec<u8>, w: u32, h: u32) -> Option<ikchain::render::PixmapMut<'_>> {
    let len = w as usize * h as usize * 4;
    if rgba.len() < len {
        rgba.resize(len, 0);
    }
    ikchain::render::PixmapMut::from_bytes(&mut rgba[..len], w, h)
}

impl Page {
    /// The app's canvas changed (a script with its own, a link's): the output follows the
    /// page's next [`ik_set_output`].
    fn set_size(&mut self, size: (u32, u32)) {
        if size != self.size {
            self.size = size;
            self.out = None;
        }
    }
}

/// Frames from now on are drawn at `w` x `h` device pixels (the canvas's displayed size times
/// `devicePixelRatio`, so a high-density screen shows them sharp); the app keeps its own
/// canvas and coordinates (the pointer stays in app pixels), and the panels keep their layout
/// in app pixels, scaled with the picture. 1 when taken, 0 for a side out of 1 to
/// `MAX_SIDE` or more than 64 Mpixels (the output stays as it was).
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_output(w: u32, h: u32) -> u32 {
    let max = ikchain::MAX_SIDE;
    if w == 0 || h == 0 || w > max || h > max || w as u64 * h as u64 > 1 << 26 {
        return 0;
    }
    with_page(0, |p| {
        p.out = Some((w, h)).filter(|&o| o != p.size);
        1
    })
}

/// The width of a frame's pixels as [`ik_frame`] draws them (see [`ik_set_output`]).
#[unsafe(no_mangle)]
pub extern "C" fn ik_out_width() -> u32 {
    with_page(0, |p| p.out.unwrap_or(p.size).0)
}

/// Their height.
#[unsafe(no_mangle)]
pub extern "C" fn ik_out_height() -> u32 {
    with_page(0, |p| p.out.unwrap_or(p.size).1)
}

/// The address of the RGBA pixels, row by row: after [`ik_frame`] `ik_out_width() *
/// ik_out_height() * 4` bytes, after [`ik_draw_scene`] `ik_width() * ik_height() * 4`.
#[unsafe(no_mangle)]
pub extern "C" fn ik_pixels() -> usize {
    with_page(0, |p| p.rgba.as_ptr() as usize)
}

/// The canvas width, pixels.
#[unsafe(no_mangle)]
pub extern "C" fn ik_width() -> u32 {
    with_page(0, |p| p.size.0)
}

/// The canvas height, pixels.
#[unsafe(no_mangle)]
pub extern "C" fn ik_height() -> u32 {
    with_page(0, |p| p.size.1)
}

/// The resolution of the page's clock (`performance.now()`), microseconds, as the page
/// measured it: the live panel then shows solve times as means of the last frames.
#[unsafe(no_mangle)]
pub extern "C" fn ik_set_clock_resolution(micros: f64) {
    with_page((), |p| p.clock_us = micros)
}

/// The address of the last text handed out (UTF-8).
#[unsafe(no_mangle)]
pub extern "C" fn ik_text() -> usize {
    with_page(0, |p| p.text.as_ptr() as usize)
}

/// Its length in bytes.
#[unsafe(no_mangle)]
pub extern "C" fn ik_text_len() -> usize {
    with_page(0, |p| p.text.len())
}

/// Takes the next message the app said (into the text); 0 when there is none.
#[unsafe(no_mangle)]
pub extern "C" fn ik_next_message() -> u32 {
    with_page(0, |p| {
        if p.messages.is_empty() {
            return 0;
        }
        p.text = p.messages.remove(0).into_bytes();
        1
    })
}

/// Downloads waiting (screenshots, recordings).
#[unsafe(no_mangle)]
pub extern "C" fn ik_downloads() -> u32 {
    with_page(0, |p| p.downloads.len() as u32)
}

/// Download `i`'s name, into the text; 0 if there is no such download.
#[unsafe(no_mangle)]
pub extern "C" fn ik_download_name(i: u32) -> u32 {
    with_page(0, |p| match p.downloads.get(i as usize) {
        Some(d) => {
            p.text = d.name.clone().into_bytes();
            1
        }
        None => 0,
    })
}

/// The address of download `i`'s bytes.
#[unsafe(no_mangle)]
pub extern "C" fn ik_download_bytes(i: u32) -> usize {
    with_page(0, |p| {
        p.downloads
            .get(i as usize)
            .map_or(0, |d| d.bytes.as_ptr() as usize)
    })
}

/// Their length.
#[unsafe(no_mangle)]
pub extern "C" fn ik_download_len(i: u32) -> usize {
    with_page(0, |p| {
        p.downloads.get(i as usize).map_or(0, |d| d.bytes.len())
    })
}

/// Forgets the downloads once the page has handed them over.
#[unsafe(no_mangle)]
pub extern "C" fn ik_downloads_done() {
    with_page((), |p| p.downloads.clear())
}
