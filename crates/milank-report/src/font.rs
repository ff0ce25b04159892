//! The one font of every figure: DejaVu Sans (`data/fonts/DejaVuSans.ttf`, Bitstream Vera
//! licence in `data/fonts/LICENSE`), compiled into the library so that the PNG of a figure
//! never depends on the fonts of the machine that draws it, and the SVG names the same
//! family ([`FAMILY`]) so that a viewer with DejaVu Sans shows the same picture.
//!
//! Text widths for layout (label boxes, margins, legends) are the sum of the glyphs'
//! horizontal advances from the font's `hmtx` table scaled by size / units-per-em (kerning
//! ignored: DejaVu Sans kerns Latin pairs by at most a few per cent of the advance, covered by
//! the [`BOX_MARGIN`] added to every box).

use std::sync::OnceLock;

/// The bundled TrueType file.
pub const TTF: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// Its family name, as SVG `font-family` and as the PNG renderer's only font.
pub const FAMILY: &str = "DejaVu Sans";

/// Relative margin added to measured widths (kerning and rounding of the renderer).
pub const BOX_MARGIN: f64 = 0.04;

/// Ascender and descender of the font as fractions of the size (DejaVu Sans: `hhea`
/// ascender 1901 / 2048, descender -483 / 2048).
pub const ASCENT: f64 = 0.928;
/// See [`ASCENT`].
pub const DESCENT: f64 = 0.236;

fn face() -> &'static ttf_parser::Face<'static> {
    static FACE: OnceLock<ttf_parser::Face<'static>> = OnceLock::new();
    FACE.get_or_init(|| {
        ttf_parser::Face::parse(TTF, 0).expect("the bundled DejaVu Sans is a valid TrueType file")
    })
}

/// Whether the font has a glyph for `c` (else the renderer would draw a box).
pub fn has_glyph(c: char) -> bool {
    face().glyph_index(c).is_some_and(|g| g.0 != 0)
}

/// Width in px of `text` drawn at `size_px` (advances only, plus [`BOX_MARGIN`]); a character
/// without a glyph counts as the width of the missing-glyph box.
pub fn text_width_px(text: &str, size_px: f64) -> f64 {
    let f = face();
    let upem = f.units_per_em() as f64;
    let units: f64 = text
        .chars()
        .map(|c| {
            let g = f.glyph_index(c).unwrap_or(ttf_parser::GlyphId(0));
            f.glyph_hor_advance(g).unwrap_or(0) as f64
        })
        .sum();
    units / upem * size_px * (1.0 + BOX_MARGIN)
}

/// Height in px of a line of text at `size_px` (ascender + descender).
pub fn line_height_px(size_px: f64) -> f64 {
    (ASCENT + DESCENT) * size_px
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_match_the_font_tables() {
        let f = face();
        // The constants are the font's hhea values.
        assert_eq!(f.units_per_em(), 2048);
        assert!((f.ascender() as f64 / 2048.0 - ASCENT).abs() < 1e-3);
        assert!((-(f.descender() as f64) / 2048.0 - DESCENT).abs() < 1e-3);
        // Monospaced digits in DejaVu Sans: advance 1303 units (0.636 em) each.
        let w = text_width_px("0123456789", 20.0);
        assert!((w - 10.0 * 1303.0 / 2048.0 * 20.0 * (1.0 + BOX_MARGIN)).abs() < 1e-9);
        assert!(text_width_px("WWW", 10.0) > text_width_px("iii", 10.0));
    }

    #[test]
    fn greek_subscripts_and_symbols_are_covered() {
        for c in "εψΩθωαπ₀₁₂₃₄₅₆₇₈₉⁰¹²³⁴⁵⁶⁷⁸⁹⁻×°−·ₘₐₓᵢₙ".chars()
        {
            assert!(has_glyph(c), "{c} (U+{:04X})", c as u32);
        }
        // A character outside the font (a CJK ideograph) is reported missing.
        assert!(!has_glyph('\u{4E00}'));
    }
}
