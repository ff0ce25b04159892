//! PNG of an SVG figure: the SVG text parsed by `usvg` and drawn by `resvg` (tiny-skia) with
//! a font database that holds only the bundled DejaVu Sans ([`super::font`]), never the
//! machine's fonts, so the PNG is the same picture on every machine; `scale` pixels per SVG
//! px (2 gives about 200 dpi for an 11-inch-wide figure).

use std::sync::{Arc, OnceLock};

use super::font::{FAMILY, TTF};
use milank::error::{Error, Result};

/// Device pixels per SVG px of the figures' PNGs.
pub const PNG_SCALE: f32 = 2.0;

fn fontdb() -> Arc<resvg::usvg::fontdb::Database> {
    static DB: OnceLock<Arc<resvg::usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = resvg::usvg::fontdb::Database::new();
        db.load_font_data(TTF.to_vec());
        // Every generic family resolves to the bundled font.
        db.set_sans_serif_family(FAMILY);
        db.set_serif_family(FAMILY);
        db.set_monospace_family(FAMILY);
        db.set_cursive_family(FAMILY);
        db.set_fantasy_family(FAMILY);
        Arc::new(db)
    })
    .clone()
}

fn err(what: &str, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: std::path::PathBuf::from(what),
        source: std::io::Error::other(format!("drawing the figure failed: {e}")),
    }
}

/// The PNG bytes of an SVG document at `scale` device pixels per px, on white.
pub fn png_of_svg(svg: &str, scale: f32) -> Result<Vec<u8>> {
    let opt = resvg::usvg::Options {
        font_family: FAMILY.to_string(),
        fontdb: fontdb(),
        ..Default::default()
    };
    let tree = resvg::usvg::Tree::from_str(svg, &opt).map_err(|e| err("SVG", e))?;
    let size = tree
        .size()
        .to_int_size()
        .scale_by(scale)
        .ok_or_else(|| err("SVG", "empty image"))?;
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| err("SVG", "image too large"))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().map_err(|e| err("PNG", e))
}
