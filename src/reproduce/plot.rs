//! SVG figures for `jamcheck reproduce`, drawn with plotters' SVG backend.
//!
//! plotters is pure Rust; with its default features off (no `ttf`, no `ab_glyph`) it needs no
//! font or system library: text extents are estimated and labels are written as SVG `<text>`
//! elements, so the viewer chooses the (sans-serif) font. Every function returns the SVG text;
//! the caller writes it (atomically, [`crate::output::write_atomic`]).
//!
//! Three kinds of figure: stacked time panels ([`panels`]: trajectories over jamming shaded by
//! its density, markers, vertical rules), a grouped bar chart with error bars and reference
//! markers ([`grouped_bars`]), and lines with error bars ([`error_lines`]).
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The Okabe–Ito colour-blind-safe palette (yellow left out: invisible on white).
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// Pixels reserved right of a time panel for its legend.
pub const LEGEND_WIDTH: u32 = 230;

/// The shading colour of jamming.
pub const JAM: RGBColor = RGBColor(200, 40, 40);

/// The i-th palette colour (cycling).
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// A polyline with a legend entry.
#[derive(Debug, Clone)]
pub struct Line {
    /// Legend text.
    pub label: String,
    /// (x, y), in increasing x.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
}

/// Point markers with a legend entry.
#[derive(Debug, Clone)]
pub struct Markers {
    /// Legend text.
    pub label: String,
    /// (x, y).
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Radius in pixels.
    pub size: u32,
}

/// A vertical dashed rule with its legend text (e.g. "t_C = 3.93").
#[derive(Debug, Clone)]
pub struct Rule {
    /// Legend text.
    pub label: String,
    /// x.
    pub x: f64,
    /// Colour.
    pub color: RGBColor,
}

impl Rule {
    /// The black vertical line marking the consensus time t_C, when the run reached D_ε.
    pub fn t_consensus(t: Option<f64>) -> Vec<Rule> {
        t.map(|t| Rule {
            label: format!("t_C = {t:.2}"),
            x: t,
            color: plotters::style::BLACK,
        })
        .into_iter()
        .collect()
    }
}

/// One time panel.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// x-axis description (with unit).
    pub x_label: String,
    /// y-axis description.
    pub y_label: String,
    /// x range.
    pub x_range: (f64, f64),
    /// y range.
    pub y_range: (f64, f64),
    /// Background shading: (x0, x1, fraction of [x0, x1] jammed ∈ [0, 1]).
    pub shading: Vec<(f64, f64, f64)>,
    /// Legend text of the shading (none: no legend entry).
    pub shading_label: Option<String>,
    /// A highlighted x-range (e.g. the range a zoomed panel shows), with its legend text.
    pub highlight: Option<(f64, f64, String)>,
    /// The polylines.
    pub lines: Vec<Line>,
    /// Point markers.
    pub markers: Vec<Markers>,
    /// Vertical rules.
    pub rules: Vec<Rule>,
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Panels stacked vertically, `width` × `panel_height` pixels each.
///
/// # Errors
/// The drawing backend's message (only for degenerate ranges).
pub fn panels(width: u32, panel_height: u32, ps: &[Panel]) -> Result<String, String> {
    let mut s = String::new();
    {
        let h = panel_height * ps.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut s, (width, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let areas = root.split_evenly((ps.len().max(1), 1));
        for (p, area) in ps.iter().zip(areas.iter()) {
            draw_panel(p, area)?;
        }
        root.present().map_err(err)?;
    }
    Ok(s)
}

/// A legend entry's symbol.
#[derive(Debug, Clone, Copy)]
enum Key {
    Line(RGBColor),
    Dashed(RGBColor),
    Fill(RGBColor, f64),
    Outline,
    Dot(RGBColor),
}

fn draw_panel(p: &Panel, area: &DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String> {
    let (x0, x1) = p.x_range;
    let (y0, y1) = p.y_range;
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 17))
        .margin(12)
        .margin_right(LEGEND_WIDTH)
        .x_label_area_size(42)
        .y_label_area_size(62)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .light_line_style(WHITE.mix(0.0))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let mut legend: Vec<(Key, String)> = Vec::new();
    if !p.shading.is_empty() {
        let rects = p
            .shading
            .iter()
            .filter(|(_, _, f)| *f > 0.0)
            .map(|(a, b, f)| {
                Rectangle::new(
                    [(*a, y0), (*b, y1)],
                    JAM.mix(0.08 + 0.37 * f.clamp(0.0, 1.0)).filled(),
                )
            });
        chart.draw_series(rects).map_err(err)?;
        if let Some(label) = &p.shading_label {
            legend.push((Key::Fill(JAM, 0.4), label.clone()));
        }
    }
    if let Some((a, b, label)) = &p.highlight {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(*a, y0), (*b, y1)],
                BLACK.stroke_width(2),
            )))
            .map_err(err)?;
        legend.push((Key::Outline, label.clone()));
    }
    for l in &p.lines {
        chart
            .draw_series(LineSeries::new(
                l.points.iter().copied(),
                l.color.stroke_width(2),
            ))
            .map_err(err)?;
        legend.push((Key::Line(l.color), l.label.clone()));
    }
    for m in &p.markers {
        let (c, r) = (m.color, m.size);
        chart
            .draw_series(
                m.points
                    .iter()
                    .map(move |&(x, y)| Circle::new((x, y), r, c.filled())),
            )
            .map_err(err)?;
        legend.push((Key::Dot(c), m.label.clone()));
    }
    for r in &p.rules {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(r.x, y0), (r.x, y1)],
                6,
                4,
                r.color.stroke_width(2),
            ))
            .map_err(err)?;
        legend.push((Key::Dashed(r.color), r.label.clone()));
    }
    // The legend sits in the right margin, beside the plot, so it never hides data.
    let base = area.get_base_pixel();
    let plot = chart.plotting_area();
    let (pr, pt) = {
        let (px, py) = plot.get_base_pixel();
        (px + plot.dim_in_pixel().0 as i32 - base.0, py - base.1)
    };
    let font = ("sans-serif", 13).into_font().color(&BLACK);
    for (k, (key, label)) in legend.iter().enumerate() {
        let (x, y) = (pr + 16, pt + 8 + 19 * k as i32);
        match *key {
            Key::Line(c) => area.draw(&PathElement::new(
                vec![(x, y), (x + 20, y)],
                c.stroke_width(2),
            )),
            Key::Dashed(c) => area
                .draw(&PathElement::new(
                    vec![(x, y), (x + 7, y)],
                    c.stroke_width(2),
                ))
                .and_then(|_| {
                    area.draw(&PathElement::new(
                        vec![(x + 13, y), (x + 20, y)],
                        c.stroke_width(2),
                    ))
                }),
            Key::Fill(c, a) => area.draw(&Rectangle::new(
                [(x, y - 6), (x + 20, y + 6)],
                c.mix(a).filled(),
            )),
            Key::Outline => area.draw(&Rectangle::new(
                [(x, y - 6), (x + 20, y + 6)],
                BLACK.stroke_width(2),
            )),
            Key::Dot(c) => area.draw(&Circle::new((x + 10, y), 4, c.filled())),
        }
        .map_err(err)?;
        area.draw(&Text::new(
            label.clone(),
            (x + 28, y),
            font.clone().pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// One bar group member: a value with an error half-width and an optional reference value
/// (drawn as a hollow diamond).
#[derive(Debug, Clone)]
pub struct Bar {
    /// Height.
    pub value: f64,
    /// Error bar half-width (e.g. the standard deviation).
    pub error: f64,
    /// A reference value to compare with (the paper's).
    pub reference: Option<f64>,
    /// A short text drawn above the bar (e.g. "∞" for a run that never reached consensus).
    pub note: Option<String>,
}

/// A grouped bar chart: `groups[g][m]` is member m of group g; `members` names (and colours)
/// the members; `reference_label` is the legend text of the reference markers.
///
/// # Errors
/// The drawing backend's message.
#[allow(clippy::too_many_arguments)]
pub fn grouped_bars(
    (width, height): (u32, u32),
    title: &str,
    y_label: &str,
    group_names: &[String],
    members: &[String],
    groups: &[Vec<Bar>],
    reference_label: &str,
) -> Result<String, String> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let ymax = groups
            .iter()
            .flatten()
            .map(|b| (b.value + b.error).max(b.reference.unwrap_or(0.0)))
            .fold(0.0, f64::max)
            * 1.25;
        let ng = groups.len() as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(62)
            .build_cartesian_2d(0.0..ng, 0.0..ymax)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(WHITE.mix(0.0))
            .x_label_formatter(&|_| String::new())
            .y_desc(y_label)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        // Group names centred under each group (plotters' tick labels fall on round numbers).
        for (g, name) in group_names.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(g as f64 + 0.5, 0.0));
            root.draw(&Text::new(
                name.clone(),
                (px, py + 10),
                ("sans-serif", 14)
                    .into_font()
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Center, VPos::Top)),
            ))
            .map_err(err)?;
        }
        let nm = members.len().max(1) as f64;
        let w = 0.8 / nm;
        for (m, name) in members.iter().enumerate() {
            let c = color(m);
            let left = |g: usize| g as f64 + 0.1 + w * m as f64;
            chart
                .draw_series(groups.iter().enumerate().filter_map(|(g, bars)| {
                    bars.get(m).map(|b| {
                        Rectangle::new(
                            [(left(g) + 0.01, 0.0), (left(g) + w - 0.01, b.value)],
                            c.mix(0.75).filled(),
                        )
                    })
                }))
                .map_err(err)?
                .label(name)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 18, y + 6)], c.mix(0.75).filled())
                });
            chart
                .draw_series(groups.iter().enumerate().filter_map(|(g, bars)| {
                    bars.get(m).filter(|b| b.error > 0.0).map(|b| {
                        ErrorBar::new_vertical(
                            left(g) + w / 2.0,
                            b.value - b.error,
                            b.value,
                            b.value + b.error,
                            BLACK.stroke_width(1),
                            6,
                        )
                    })
                }))
                .map_err(err)?;
        }
        for (g, bars) in groups.iter().enumerate() {
            for (m, b) in bars.iter().enumerate() {
                if let Some(note) = &b.note {
                    let x = g as f64 + 0.1 + w * m as f64 + w / 2.0;
                    let (px, py) = chart.backend_coord(&(x, b.value));
                    root.draw(&Text::new(
                        note.clone(),
                        (px, py - 4),
                        ("sans-serif", 15)
                            .into_font()
                            .color(&color(m))
                            .pos(Pos::new(HPos::Center, VPos::Bottom)),
                    ))
                    .map_err(err)?;
                }
            }
        }
        let refs: Vec<(f64, f64)> = groups
            .iter()
            .enumerate()
            .flat_map(|(g, bars)| {
                bars.iter().enumerate().filter_map(move |(m, b)| {
                    b.reference
                        .map(|r| (g as f64 + 0.1 + w * m as f64 + w / 2.0, r))
                })
            })
            .collect();
        if !refs.is_empty() {
            chart
                .draw_series(refs.iter().map(|&(x, y)| {
                    EmptyElement::at((x, y))
                        + Polygon::new(
                            vec![(0, -6), (6, 0), (0, 6), (-6, 0)],
                            WHITE.mix(0.0).filled(),
                        )
                        + PathElement::new(
                            vec![(0, -6), (6, 0), (0, 6), (-6, 0), (0, -6)],
                            BLACK.stroke_width(2),
                        )
                }))
                .map_err(err)?
                .label(reference_label)
                .legend(|(x, y)| {
                    PathElement::new(
                        vec![
                            (x + 9, y - 6),
                            (x + 15, y),
                            (x + 9, y + 6),
                            (x + 3, y),
                            (x + 9, y - 6),
                        ],
                        BLACK.stroke_width(2),
                    )
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(s)
}

/// A curve with error bars: points (x, mean, lo, hi).
#[derive(Debug, Clone)]
pub struct ErrorLine {
    /// Legend text.
    pub label: String,
    /// (x, centre, low, high).
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// Curves with vertical error bars.
///
/// # Errors
/// The drawing backend's message.
pub fn error_lines(
    (width, height): (u32, u32),
    title: &str,
    (x_label, y_label): (&str, &str),
    (x_range, y_range): ((f64, f64), (f64, f64)),
    lines: &[ErrorLine],
) -> Result<String, String> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(62)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .light_line_style(WHITE.mix(0.0))
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        for (k, l) in lines.iter().enumerate() {
            let c = color(k);
            chart
                .draw_series(LineSeries::new(
                    l.points.iter().map(|p| (p.0, p.1)),
                    c.stroke_width(2),
                ))
                .map_err(err)?
                .label(&l.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
            chart
                .draw_series(
                    l.points
                        .iter()
                        .map(|p| ErrorBar::new_vertical(p.0, p.2, p.1, p.3, c.stroke_width(1), 6)),
                )
                .map_err(err)?;
            chart
                .draw_series(
                    l.points
                        .iter()
                        .map(|p| Circle::new((p.0, p.1), 3, c.filled())),
                )
                .map_err(err)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(s)
}

/// The fraction of each of `bins` equal bins of [x0, x1] covered by the (sorted, disjoint)
/// intervals, as (left, right, fraction) — the jamming density that replaces thousands of
/// overlapping rectangles at σ = 10⁵ or for the communication-aware attack. Adjacent bins with
/// the same fraction (to 1/50) are merged.
pub fn density(
    intervals: &[(f64, f64)],
    (x0, x1): (f64, f64),
    bins: usize,
) -> Vec<(f64, f64, f64)> {
    let bins = bins.max(1);
    let w = (x1 - x0) / bins as f64;
    let mut cover = vec![0.0f64; bins];
    for &(a, e) in intervals {
        let (a, e) = (a.max(x0), e.min(x1));
        if e <= a {
            continue;
        }
        let first = (((a - x0) / w).floor() as usize).min(bins - 1);
        let last = (((e - x0) / w).floor() as usize).min(bins - 1);
        for (b, c) in cover.iter_mut().enumerate().take(last + 1).skip(first) {
            let lo = x0 + b as f64 * w;
            let hi = lo + w;
            *c += (e.min(hi) - a.max(lo)).max(0.0);
        }
    }
    let mut out: Vec<(f64, f64, f64)> = Vec::new();
    for (b, c) in cover.iter().enumerate() {
        let f = ((c / w).clamp(0.0, 1.0) * 50.0).round() / 50.0;
        let lo = x0 + b as f64 * w;
        match out.last_mut() {
            Some(last) if last.2 == f => last.1 = lo + w,
            _ => out.push((lo, lo + w, f)),
        }
    }
    out.retain(|r| r.2 > 0.0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn density_of_half_covered_bins() {
        let d = density(&[(0.0, 0.5), (1.0, 2.0)], (0.0, 2.0), 2);
        assert_eq!(d, vec![(0.0, 1.0, 0.5), (1.0, 2.0, 1.0)]);
        assert!(density(&[], (0.0, 1.0), 10).is_empty());
    }
}
