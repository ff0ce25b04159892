//! A minimal SVG 1.1 writer for the figures: rectangles, lines, polylines and text in pixel
//! coordinates, every text in the bundled font's family ([`super::font::FAMILY`]), numbers
//! with two decimals (deterministic output: the same figure gives the same bytes).

use std::fmt::Write;

use super::font::FAMILY;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// `#RRGGBB`, upper case.
    pub fn hex(self) -> String {
        format!("#{:02X}{:02X}{:02X}", self.0, self.1, self.2)
    }
}

/// Black.
pub const BLACK: Rgb = Rgb(0, 0, 0);
/// White.
pub const WHITE: Rgb = Rgb(255, 255, 255);

/// Horizontal anchor of a text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// x is the left end.
    Start,
    /// x is the middle.
    Middle,
    /// x is the right end.
    End,
}

impl Anchor {
    fn as_str(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// Stroke of a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// Colour.
    pub color: Rgb,
    /// Width, px.
    pub width: f64,
    /// Dash pattern (dash, gap) in px, or solid.
    pub dash: Option<(f64, f64)>,
}

/// Escapes the XML special characters of a text or attribute.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

/// An SVG document being written.
pub struct Svg {
    buf: String,
}

fn stroke_attrs(s: &Stroke) -> String {
    let mut a = format!(
        "fill=\"none\" stroke=\"{}\" stroke-width=\"{:.2}\" stroke-linejoin=\"round\"",
        s.color.hex(),
        s.width
    );
    if let Some((d, g)) = s.dash {
        let _ = write!(a, " stroke-dasharray=\"{d:.1} {g:.1}\"");
    }
    a
}

impl Svg {
    /// A `width` x `height` px document on a white background.
    pub fn new(width: f64, height: f64) -> Svg {
        let mut buf = String::new();
        let _ = write!(
            buf,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" \
             viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"{FAMILY}\">\n\
             <rect x=\"0\" y=\"0\" width=\"{width:.0}\" height=\"{height:.0}\" fill=\"#FFFFFF\"/>\n"
        );
        Svg { buf }
    }

    /// A filled rectangle; `attrs` is added to the element as it is.
    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, fill: Rgb, attrs: &str) {
        let _ = writeln!(
            self.buf,
            "<rect x=\"{x:.2}\" y=\"{y:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" fill=\"{}\"{}{attrs}/>",
            fill.hex(),
            if attrs.is_empty() { "" } else { " " }
        );
    }

    /// An outlined rectangle.
    pub fn frame(&mut self, x: f64, y: f64, w: f64, h: f64, s: &Stroke) {
        let _ = writeln!(
            self.buf,
            "<rect x=\"{x:.2}\" y=\"{y:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" {}/>",
            stroke_attrs(s)
        );
    }

    /// A straight line.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), s: &Stroke) {
        let _ = writeln!(
            self.buf,
            "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" {}/>",
            a.0,
            a.1,
            b.0,
            b.1,
            stroke_attrs(s)
        );
    }

    /// A polyline through `points` (nothing for fewer than 2).
    pub fn polyline(&mut self, points: &[(f64, f64)], s: &Stroke) {
        if points.len() < 2 {
            return;
        }
        self.buf.push_str("<polyline points=\"");
        for (i, p) in points.iter().enumerate() {
            let _ = write!(
                self.buf,
                "{}{:.2},{:.2}",
                if i == 0 { "" } else { " " },
                p.0,
                p.1
            );
        }
        let _ = writeln!(self.buf, "\" {}/>", stroke_attrs(s));
    }

    /// A filled band: the region between `upper` (left to right) and `lower` (the same
    /// columns), filled and outlined with the stroke's colour and width, so that where the
    /// two meet it draws as a line of that width (`plot::draw_curve`).
    pub fn band(&mut self, upper: &[(f64, f64)], lower: &[(f64, f64)], s: &Stroke) {
        if upper.is_empty() || lower.is_empty() {
            return;
        }
        self.buf.push_str("<path d=\"M");
        for (i, p) in upper.iter().chain(lower.iter().rev()).enumerate() {
            let _ = write!(
                self.buf,
                "{}{:.2},{:.2}",
                if i == 0 { "" } else { " " },
                p.0,
                p.1
            );
        }
        let hex = s.color.hex();
        let _ = writeln!(
            self.buf,
            "Z\" fill=\"{hex}\" stroke=\"{hex}\" stroke-width=\"{:.2}\" stroke-linejoin=\"round\"/>",
            s.width
        );
    }

    /// A filled circle.
    pub fn circle(&mut self, c: (f64, f64), r: f64, fill: Rgb) {
        let _ = writeln!(
            self.buf,
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{r:.2}\" fill=\"{}\"/>",
            c.0,
            c.1,
            fill.hex()
        );
    }

    /// Text with its baseline at `y`; `rotate` turns it (degrees, clockwise) about (x, y);
    /// `class` names it for readers of the SVG (tests find labels by it).
    #[allow(clippy::too_many_arguments)]
    pub fn text(
        &mut self,
        x: f64,
        y: f64,
        text: &str,
        size_px: f64,
        anchor: Anchor,
        color: Rgb,
        rotate: Option<f64>,
        class: Option<&str>,
    ) {
        let _ = write!(
            self.buf,
            "<text x=\"{x:.2}\" y=\"{y:.2}\" font-size=\"{size_px:.1}\" text-anchor=\"{}\" fill=\"{}\"",
            anchor.as_str(),
            color.hex()
        );
        if let Some(r) = rotate {
            let _ = write!(self.buf, " transform=\"rotate({r:.1} {x:.2} {y:.2})\"");
        }
        if let Some(c) = class {
            let _ = write!(self.buf, " class=\"{c}\"");
        }
        let _ = writeln!(self.buf, ">{}</text>", escape(text));
    }

    /// Writes `s` into the document as it is (definitions: gradients, clip paths).
    pub fn raw(&mut self, s: &str) {
        self.buf.push_str(s);
    }

    /// Opens a group with the given attributes.
    pub fn open_group(&mut self, attrs: &str) {
        let _ = writeln!(self.buf, "<g {attrs}>");
    }

    /// Closes the last group.
    pub fn close_group(&mut self) {
        self.buf.push_str("</g>\n");
    }

    /// The finished document.
    pub fn finish(mut self) -> String {
        self.buf.push_str("</svg>\n");
        self.buf
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_writes_elements() {
        assert_eq!(escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        let mut s = Svg::new(10.0, 20.0);
        let st = Stroke {
            color: Rgb(31, 90, 200),
            width: 2.0,
            dash: Some((6.0, 4.0)),
        };
        s.polyline(&[(0.0, 1.0), (2.5, 3.0)], &st);
        s.polyline(&[(0.0, 1.0)], &st);
        s.text(
            1.0,
            2.0,
            "ε<1",
            12.0,
            Anchor::Middle,
            BLACK,
            None,
            Some("t"),
        );
        let out = s.finish();
        assert!(out.contains("points=\"0.00,1.00 2.50,3.00\""), "{out}");
        assert!(out.contains("stroke=\"#1F5AC8\"") && out.contains("stroke-dasharray=\"6.0 4.0\""));
        assert_eq!(out.matches("<polyline").count(), 1);
        assert!(out.contains(">ε&lt;1</text>") && out.contains("class=\"t\""));
        assert!(out.contains("font-family=\"DejaVu Sans\""));
        assert!(out.ends_with("</svg>\n"));
    }
}
