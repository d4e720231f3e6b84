//! The one PNG still-image encoder: 8-bit RGBA, fast compression, the Up filter on every row
//! (it turns mostly flat frames into zeros for the compressor at a fraction of the adaptive
//! filter's cost). The PNG sequence and the window's screenshots both write through it.

use std::io::Write;

/// Encodes `w` x `h` RGBA pixels as a PNG into `out`.
pub(crate) fn encode(out: impl Write, w: u32, h: u32, rgba: &[u8]) -> Result<(), String> {
    let mut enc = png::Encoder::new(out, w, h);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    enc.set_filter(png::Filter::Up);
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(rgba).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}
