//! The figures as a reader sees them: the PNG decodes to the SVG's size x 2 and is not blank
//! (data pixels in the plot, text pixels in the title strip, and the strip is blank without
//! a title), the same figure gives the same bytes, a missing heatmap cell is grey in the
//! PNG, thinning keeps the extremes, bad input is refused, and `milank run` writes a figure
//! per body (Greek labels, every character in the bundled font) unless `--no-plots`.

mod common;

use milank_report::plot::{
    decimate_columns, GridAxis, Heatmap, LinePlot, LineStyle, Overlay, Scale, Series, MISSING,
};
use milank_report::raster::PNG_SCALE;

/// (width, height, RGBA pixels) of a PNG.
fn decode(png: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut dec = png::Decoder::new(png);
    dec.set_transformations(png::Transformations::EXPAND);
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let ch = info.color_type.samples();
    // As RGBA.
    let px: Vec<u8> = buf
        .chunks(ch)
        .flat_map(|c| match ch {
            4 => [c[0], c[1], c[2], c[3]],
            3 => [c[0], c[1], c[2], 255],
            _ => [c[0], c[0], c[0], 255],
        })
        .collect();
    (info.width, info.height, px)
}

fn pixel(img: &(u32, u32, Vec<u8>), x: u32, y: u32) -> [u8; 4] {
    let i = 4 * (y * img.0 + x) as usize;
    [img.2[i], img.2[i + 1], img.2[i + 2], img.2[i + 3]]
}

/// Pixels in the box [x0, x1) x [y0, y1) (PNG pixels) that are dark (text: all channels <
/// 100).
fn dark_pixels(img: &(u32, u32, Vec<u8>), x0: u32, x1: u32, y0: u32, y1: u32) -> usize {
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let p = pixel(img, x, y);
            if p[0] < 100 && p[1] < 100 && p[2] < 100 {
                n += 1;
            }
        }
    }
    n
}

fn heatmap(title: &str) -> Heatmap {
    let nx = 12;
    let ny = 8;
    let periods: Vec<f64> = (0..nx)
        .map(|i| 0.3 * 10f64.powf(i as f64 / (nx - 1) as f64))
        .collect();
    let obl: Vec<f64> = (0..ny).map(|j| 5.0 * j as f64).collect();
    let mut z: Vec<f64> = (0..nx * ny).map(|k| (k % 7) as f64 + 0.5).collect();
    z[3 * nx + 4] = f64::NAN;
    Heatmap {
        title: title.into(),
        x: GridAxis {
            label: "rotation period (days)".into(),
            scale: Scale::Log,
            values: periods,
        },
        y: GridAxis {
            label: "ε₀ (°)".into(),
            scale: Scale::Linear,
            values: obl,
        },
        z,
        z_label: "Δε (°)".into(),
        z_range: None,
        overlays: vec![
            Overlay {
                label: "Cassini 2 (s4)".into(),
                style: LineStyle::Solid,
                color: None,
                points: vec![(0.4, 30.0), (1.0, 10.0), (2.5, 2.0)],
            },
            Overlay {
                label: "Cassini 4 (s4)".into(),
                style: LineStyle::Dashed,
                color: None,
                points: vec![(0.4, 5.0), (1.0, 20.0), (f64::NAN, f64::NAN), (2.0, 30.0)],
            },
        ],
    }
}

/// The `<rect ... class="cell"/>` elements of an SVG as (x, y, w, h, fill).
fn cells(svg: &str) -> Vec<(f64, f64, f64, f64, String)> {
    let attr = |el: &str, name: &str| -> String {
        let k = format!(" {name}=\"");
        let i = el.find(&k).unwrap() + k.len();
        el[i..].split('"').next().unwrap().to_string()
    };
    svg.split("<rect")
        .skip(1)
        .map(|r| r.split("/>").next().unwrap())
        .filter(|r| r.contains("class=\"cell\""))
        .map(|r| {
            let f = |n| attr(r, n).parse::<f64>().unwrap();
            (f("x"), f("y"), f("width"), f("height"), attr(r, "fill"))
        })
        .collect()
}

#[test]
fn heatmap_png_decodes_is_not_blank_and_shows_the_missing_cell_grey() {
    let fig = heatmap("amplitude of ε over P and ε₀").render().unwrap();
    let (w, h) = Heatmap::SIZE;
    let img = decode(&fig.png);
    assert_eq!(
        (img.0, img.1),
        ((w * PNG_SCALE as f64) as u32, (h * PNG_SCALE as f64) as u32)
    );
    // One cell per grid point, drawn in the PNG at its place: the missing one grey, the
    // others in ramp colours (not white).
    let c = cells(&fig.svg);
    assert_eq!(c.len(), 12 * 8);
    let s = PNG_SCALE as f64;
    let (mut grey, mut matched) = (0, 0);
    for (x, y, cw, ch, fill) in &c {
        let p = pixel(
            &img,
            ((x + cw / 2.0) * s) as u32,
            ((y + ch / 2.0) * s) as u32,
        );
        let want = if fill == "#BEBEBE" {
            grey += 1;
            [MISSING.0, MISSING.1, MISSING.2, 255]
        } else {
            let v = u32::from_str_radix(&fill[1..], 16).unwrap();
            [(v >> 16) as u8, (v >> 8) as u8, v as u8, 255]
        };
        let close = p.iter().zip(&want).all(|(a, b)| a.abs_diff(*b) <= 2);
        if fill == "#BEBEBE" {
            assert!(close, "missing cell at ({x}, {y}): {p:?}");
        }
        matched += close as usize;
    }
    assert_eq!(grey, 1);
    // A cell's centre may carry an overlay curve; the others show the cell's colour.
    assert!(matched >= 90, "{matched} of 96 cells in their colour");
    // Text in the title strip (top 30 px of the SVG).
    let title = dark_pixels(&img, 0, img.0, 0, (30.0 * s) as u32);
    assert!(title > 500, "{title} dark pixels in the title strip");
    let untitled = decode(&heatmap("").render().unwrap().png);
    assert_eq!(dark_pixels(&untitled, 0, img.0, 0, (30.0 * s) as u32), 0);
    // Greek letters and subscripts as characters, in the legend too.
    for t in ["ε₀ (°)", "Δε (°)", "Cassini 2 (s4)", "Cassini 4 (s4)"] {
        assert!(fig.svg.contains(&format!(">{t}</text>")), "{t}");
    }
}

#[test]
fn figures_are_deterministic() {
    let a = heatmap("t").render().unwrap();
    let b = heatmap("t").render().unwrap();
    assert_eq!(a, b);
    let p = line_plot();
    assert_eq!(p.render().unwrap(), p.render().unwrap());
}

fn line_plot() -> LinePlot {
    let x: Vec<f64> = (1..=9).map(|i| i as f64 * 0.25).collect();
    LinePlot {
        title: "Δε vs rotation period".into(),
        x: milank_report::plot::Axis {
            label: "P (days)".into(),
            scale: Scale::Log,
            range: None,
        },
        y: milank_report::plot::Axis {
            label: "Δε (°)".into(),
            scale: Scale::Linear,
            range: None,
        },
        series: vec![
            Series {
                label: "ε₀ = 10°".into(),
                points: x.iter().map(|p| (*p, p.sin())).collect(),
                style: LineStyle::Solid,
                markers: true,
                color: None,
            },
            Series {
                label: "ε₀ = 30°".into(),
                points: x.iter().map(|p| (*p, p.cos())).collect(),
                style: LineStyle::Dashed,
                markers: false,
                color: None,
            },
        ],
    }
}

#[test]
fn line_plot_png_has_its_series_and_legend() {
    let p = line_plot();
    let fig = p.render().unwrap();
    let img = decode(&fig.png);
    let (w, h) = LinePlot::SIZE;
    assert_eq!(img.0 as f64, w * PNG_SCALE as f64);
    assert_eq!(img.1 as f64, h * PNG_SCALE as f64);
    // Pixels of the first series' colour (tab10 blue, 31 119 180) below the header.
    let blue = (0..img.1)
        .flat_map(|y| (0..img.0).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let q = pixel(&img, x, y);
            q[0].abs_diff(31) < 8 && q[1].abs_diff(119) < 8 && q[2].abs_diff(180) < 8
        })
        .count();
    assert!(blue > 2000, "{blue} blue pixels");
    assert_eq!(
        fig.svg.matches("<circle").count(),
        9 + 1,
        "markers of series 1 and its legend sample"
    );
    for t in ["ε₀ = 10°", "ε₀ = 30°", "Δε (°)"] {
        assert!(fig.svg.contains(&format!(">{t}</text>")), "{t}");
    }
    // Round log ticks over 0.25..2.25 days.
    for t in [">0.3<", ">0.5<", ">1<", ">2<"] {
        assert!(fig.svg.contains(t), "tick {t}");
    }
}

#[test]
fn bad_input_is_refused() {
    let mut h = heatmap("t");
    h.z.pop();
    let e = h.svg().unwrap_err().to_string();
    assert!(e.contains("95 z values for a 12 x 8 grid"), "{e}");
    let mut h = heatmap("t");
    h.x.values[0] = 0.0;
    assert!(h
        .svg()
        .unwrap_err()
        .to_string()
        .contains("> 0 on a log axis"));
    let mut h = heatmap("t");
    h.y.values.swap(0, 1);
    assert!(h.svg().unwrap_err().to_string().contains("strictly"));
    let mut p = line_plot();
    p.x.range = Some((0.0, 1.0));
    assert!(p.svg().is_err(), "log axis from 0");
}

#[test]
fn thinning_keeps_extremes_and_order() {
    // 20000 points over 1000 px with one spike up and one down.
    let mut pts: Vec<(f64, f64)> = (0..20000)
        .map(|i| (i as f64 * 0.05, (i as f64 * 0.01).sin()))
        .collect();
    pts[7777].1 = 5.0;
    pts[12345].1 = -5.0;
    let d = decimate_columns(&pts);
    assert!(d.len() <= 4 * 1000 && d.len() >= 1000, "{}", d.len());
    assert!(d.contains(&pts[7777]) && d.contains(&pts[12345]));
    assert_eq!(d.first(), pts.first());
    assert_eq!(d.last(), pts.last());
    assert!(d.windows(2).all(|w| w[1].0 >= w[0].0));
}

/// `milank run` writes `<body>.svg` and `<body>.png` (obliquity, e, i for a spin body) with
/// Greek labels drawn from the bundled font, fast; `--no-plots` writes none.
#[test]
fn run_writes_a_figure_per_body_unless_no_plots() {
    let tmp = tempfile::tempdir().unwrap();
    let case = common::repo("validation/cases/kepler62_A_small.toml");
    let run = |out: &std::path::Path, extra: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_milank"))
            .arg("run")
            .arg(&case)
            .args([
                "--model",
                "ll2",
                "--years",
                "200000",
                "--output-years",
                "10",
            ])
            .args(extra)
            .arg("--out")
            .arg(out)
            .arg("--quiet")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let with = tmp.path().join("with");
    run(&with, &[]);
    // 20001 rows per body.
    let rows = std::fs::read_to_string(with.join("f.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 20001);
    let svg = std::fs::read_to_string(with.join("f.svg")).unwrap();
    for t in ["obliquity ε (°)", "eccentricity e", "inclination i (°)"] {
        assert!(svg.contains(&format!(">{t}</text>")), "{t}");
    }
    // A body without spin: e and i only.
    let svg_b = std::fs::read_to_string(with.join("b.svg")).unwrap();
    assert!(!svg_b.contains("obliquity") && svg_b.contains(">eccentricity e</text>"));
    for text in svg.split("<text").skip(1) {
        let t = text
            .split_once('>')
            .unwrap()
            .1
            .split("</text>")
            .next()
            .unwrap();
        for ch in t.chars() {
            assert!(milank_report::font::has_glyph(ch), "{ch} in {t}");
        }
    }
    let img = decode(&std::fs::read(with.join("f.png")).unwrap());
    assert!(dark_pixels(&img, 0, img.0, 0, 60) > 500, "title text");
    // The 20001-row history is thinned: at most 4 points per pixel column per panel.
    let biggest = svg
        .split("<polyline points=\"")
        .skip(1)
        .map(|p| p.split('"').next().unwrap().split(' ').count())
        .max()
        .unwrap();
    assert!(biggest <= 4 * 1000, "{biggest} points in one polyline");
    let without = tmp.path().join("without");
    run(&without, &["--no-plots"]);
    let files: Vec<String> = std::fs::read_dir(&without)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        files
            .iter()
            .all(|f| !f.ends_with(".svg") && !f.ends_with(".png")),
        "{files:?}"
    );
    assert!(files.contains(&"f.csv".to_string()));
    // The CSVs do not depend on the figures.
    assert_eq!(
        std::fs::read(with.join("f.csv")).unwrap(),
        std::fs::read(without.join("f.csv")).unwrap()
    );
}

/// A 20000-row body (three panels, SVG and PNG) whose curve zig-zags across every pixel
/// column is drawn as the band it fills (`plot::draw_curve`): one filled path per panel,
/// no 20000-point polyline; its cost is measured in `benches/kernels.rs` (`figures`), not
/// here.
#[test]
fn a_20000_row_figure_draws_its_zigzag_as_a_band() {
    use milank::simulate::Model;
    use milank_report::{render_both, Curve, Panel};
    let pts: Vec<(f64, f64)> = (0..20000)
        .map(|i| {
            (
                i as f64 * 0.05,
                (i as f64 * 0.013).sin() + 0.1 * (i as f64 * 0.9).sin(),
            )
        })
        .collect();
    let panel = |y: &str| Panel {
        x_label: "time (kyr)".into(),
        y_label: y.into(),
        curves: vec![Curve {
            label: "RD4".into(),
            model: Model::Rd4,
            points: pts.clone(),
        }],
        vlines: Vec::new(),
        x_range: None,
    };
    let panels = [panel("ε (°)"), panel("e"), panel("i (°)")];
    let fig = render_both("bands", &panels, 1000, 300).unwrap();
    assert!(fig.png.len() > 1000);
    assert_eq!(
        fig.svg.matches("<path d=\"M").count(),
        3,
        "one band per panel"
    );
    // The curve's own polylines: none (the legend sample is the one left).
    let curve_polylines = fig
        .svg
        .split("<polyline points=\"")
        .skip(1)
        .filter(|p| p.split('"').next().unwrap_or("").split(' ').count() > 2)
        .count();
    assert_eq!(curve_polylines, 0, "{}", fig.svg.len());
}

/// A dense heatmap (400 x 181 cells, the insolation figure's most) is one embedded image and
/// has no seams: every PNG pixel inside the cells' extent has a ramp colour, none is the
/// white background.
#[test]
fn dense_heatmap_has_no_seams() {
    let (nx, ny) = (400, 181);
    let h = Heatmap {
        title: "seams".into(),
        x: GridAxis {
            label: "time (kyr)".into(),
            scale: Scale::Linear,
            values: (0..nx).map(|i| i as f64 * 2.5).collect(),
        },
        y: GridAxis {
            label: "latitude (°)".into(),
            scale: Scale::Linear,
            values: (0..ny).map(|j| -90.0 + j as f64).collect(),
        },
        z: (0..nx * ny).map(|k| (k as f64 * 0.37).sin()).collect(),
        z_label: "z".into(),
        z_range: None,
        overlays: Vec::new(),
    };
    let fig = h.render().unwrap();
    // Above RASTER_CELLS the cells are one embedded PNG, not one rectangle each: the SVG of
    // the insolation figure's largest grid stays well under 1 MB (it was 6 MB of rects).
    assert!(nx * ny > milank_report::plot::RASTER_CELLS);
    assert!(cells(&fig.svg).is_empty());
    assert!(fig.svg.len() < 1_000_000, "{} bytes", fig.svg.len());
    let image = fig
        .svg
        .split("<image")
        .nth(1)
        .expect("an <image> of the cells");
    let attr = |name: &str| -> f64 {
        let v = image.split(&format!(" {name}=\"")).nth(1).unwrap();
        v[..v.find('"').unwrap()].parse().unwrap()
    };
    let (x0, y0) = (attr("x"), attr("y"));
    let (x1, y1) = (x0 + attr("width"), y0 + attr("height"));
    let s = PNG_SCALE as f64;
    let img = decode(&fig.png);
    // Inside by 2 device pixels (the frame line is drawn over the border).
    let (px0, px1) = ((x0 * s) as u32 + 2, (x1 * s) as u32 - 2);
    let (py0, py1) = ((y0 * s) as u32 + 2, (y1 * s) as u32 - 2);
    let mut white = 0;
    for y in py0..py1 {
        for x in px0..px1 {
            let p = pixel(&img, x, y);
            if p[0] > 250 && p[1] > 250 && p[2] > 250 {
                white += 1;
            }
        }
    }
    assert_eq!(white, 0, "white pixels between cells");
}

/// A one-model figure has no legend (its title names the model), and stacked panels that
/// share their x axis name it once, under the last panel; panels with different x axes keep
/// each its own label.
#[test]
fn one_series_has_no_legend_and_a_shared_x_axis_is_named_once() {
    use milank::simulate::Model;
    use milank_report::{render, Curve, Panel};
    let curve = |label: &str, model: Model| Curve {
        label: label.into(),
        model,
        points: (0..50)
            .map(|i| (i as f64, (i as f64 * 0.2).sin()))
            .collect(),
    };
    let panel = |x: &str, curves: Vec<Curve>| Panel {
        x_label: x.into(),
        y_label: "y".into(),
        curves,
        vlines: Vec::new(),
        x_range: None,
    };
    let count = |svg: &str, class: &str| svg.matches(&format!("class=\"{class}\"")).count();
    let one = [1, 2, 3].map(|_| panel("time (kyr)", vec![curve("RD4", Model::Rd4)]));
    let svg = render("one model", &one, 800, 200).unwrap();
    assert_eq!(count(&svg, "legend"), 0, "one series: no legend");
    assert_eq!(count(&svg, "xlabel"), 1, "a shared x axis is named once");
    assert_eq!(svg.matches(">time (kyr)</text>").count(), 1);
    let two = [1, 2].map(|_| {
        panel(
            "time (kyr)",
            vec![curve("RD4", Model::Rd4), curve("LL2", Model::Ll2)],
        )
    });
    let svg = render("two models", &two, 800, 200).unwrap();
    assert_eq!(count(&svg, "legend"), 2, "one legend entry per series");
    let apart = [
        panel("time (kyr)", vec![curve("RD4", Model::Rd4)]),
        panel("frequency (″/yr)", vec![curve("RD4", Model::Rd4)]),
    ];
    assert_eq!(
        count(&render("apart", &apart, 800, 200).unwrap(), "xlabel"),
        2
    );
}
