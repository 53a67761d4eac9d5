//! The task-space figures: targets and homes in equal-scale panels, with their legends.

use super::*;

/// Margin, x-label height and y-label width of every spatial panel (pixels).
pub(super) const PANEL_MARGIN: u32 = 12;
pub(super) const PANEL_X_LABELS: u32 = 55;
pub(super) const PANEL_Y_LABELS: u32 = 75;

/// Ranges around the box `(x0, x1) × (y0, y1)` (with a 10 % margin) that a `width` × `height`
/// pixel plot shows at one scale on both axes: the same pixels per metre on x and y.
pub(super) fn equal_scale_ranges(
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (width, height): (f64, f64),
) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (width.max(1.0), height.max(1.0));
    let (dx, dy) = (1.1 * (x1 - x0).max(1e-9), 1.1 * (y1 - y0).max(1e-9));
    let px_per_m = (w / dx).min(h / dy);
    let (hx, hy) = (0.5 * w / px_per_m, 0.5 * h / px_per_m);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    ((cx - hx, cx + hx), (cy - hy, cy + hy))
}

/// A chart with equal scales on both axes (the same pixels per metre) around `points`, its
/// mesh and axis labels `x_desc`, `y_desc` drawn: the frame of every spatial panel.
pub(super) fn square_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    points: impl Iterator<Item = (f64, f64)>,
    (x_desc, y_desc): (&str, &str),
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, DrawError> {
    let (xs, ys): (Vec<f64>, Vec<f64>) = points.unzip();
    let (xr, yr) = (finite_range(xs.into_iter()), finite_range(ys.into_iter()));
    // The plot is what the caption, the margins and the label areas leave of the area.
    // (The caption takes its text height plus plotters' padding of up to 5 px above and below.)
    let style: TextStyle = (FONT, LABEL).into();
    let (_, text_h) = area.estimate_text_size(title, &style).map_err(e)?;
    let caption_h = text_h + 2 * (text_h / 2).min(5);
    let (w, h) = area.dim_in_pixel();
    let plot = (
        w.saturating_sub(2 * PANEL_MARGIN + PANEL_Y_LABELS) as f64,
        h.saturating_sub(2 * PANEL_MARGIN + PANEL_X_LABELS + caption_h) as f64,
    );
    let ((x0, x1), (y0, y1)) = equal_scale_ranges(xr, yr, plot);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, LABEL))
        .margin(PANEL_MARGIN)
        .x_label_area_size(PANEL_X_LABELS)
        .y_label_area_size(PANEL_Y_LABELS)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .max_light_lines(2)
        .light_line_style(RGBColor(240, 240, 240))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(e)?;
    Ok(chart)
}

/// The corner of the box `(x0, x1) × (y0, y1)` whose quarter holds the fewest of `points`: where
/// a legend hides least.
pub(super) fn emptiest_corner(
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    points: impl Iterator<Item = (f64, f64)>,
) -> SeriesLabelPosition {
    let (xm, ym) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let mut count = [0usize; 4];
    for (x, y) in points {
        count[usize::from(x >= xm) + 2 * usize::from(y >= ym)] += 1;
    }
    let corners = [
        SeriesLabelPosition::LowerLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::UpperRight,
    ];
    let best = (0..4).min_by_key(|&k| count[k]).unwrap_or(1);
    corners[best].clone()
}

/// Draws the series labels of `chart` at `pos`.
pub(super) fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    pos: SeriesLabelPosition,
) -> Res {
    chart
        .configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(120, 120, 120))
        .label_font((FONT, TICK))
        .draw()
        .map_err(e)
}

/// Width of the error colour bar beside the target panels (pixels).
pub(super) const ERROR_BAR: u32 = 150;

/// The top of the error colour scale (mm) over `runs`' targets: the 95th percentile of their
/// errors (so that a few outliers do not wash out the rest), and whether some errors lie above.
pub(super) fn error_scale(runs: &[&RunFiles]) -> (f64, bool) {
    let mut errs: Vec<f64> = runs
        .iter()
        .flat_map(|r| r.train.iter().chain(&r.test))
        .map(target_error_mm)
        .filter(|v| v.is_finite())
        .collect();
    if errs.is_empty() {
        return (1.0, false);
    }
    errs.sort_by(f64::total_cmp);
    let top = errs[(errs.len() - 1) * 95 / 100].max(1e-3);
    (top, errs[errs.len() - 1] > top)
}

/// The distance (mm) between a target and the position reached for it.
pub(super) fn target_error_mm(t: &TargetRow) -> f64 {
    1e3 * t
        .target
        .iter()
        .zip(&t.reached)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt()
}

/// One scatter panel of the projection `(a, b)`: every training target (circle) and test target
/// (triangle) coloured by its error on the scale `[0, top]` mm, joined to the position reached.
pub(super) fn target_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    run: &RunFiles,
    (a, b): (usize, usize),
    top: f64,
    with_legend: bool,
) -> Res {
    let pts = run
        .train
        .iter()
        .chain(&run.test)
        .flat_map(|t: &TargetRow| [(t.target[a], t.target[b]), (t.reached[a], t.reached[b])]);
    let axes = run.axes();
    let (xd, yd) = (format!("{} [m]", axes[a]), format!("{} [m]", axes[b]));
    let mut chart = square_chart(area, title, pts, (&xd, &yd))?;
    let grey = RGBColor(120, 120, 120);
    let lines = run
        .train
        .iter()
        .chain(&run.test)
        .map(|t| PathElement::new(vec![(t.target[a], t.target[b]), (t.reached[a], t.reached[b])], grey));
    chart.draw_series(lines).map_err(e)?;
    let fill = |t: &TargetRow| viridis(target_error_mm(t) / top).filled();
    let edge = RGBColor(60, 60, 60);
    chart
        .draw_series(
            run.train
                .iter()
                .map(|t| Circle::new((t.target[a], t.target[b]), 6, fill(t))),
        )
        .map_err(e)?;
    chart
        .draw_series(
            run.train
                .iter()
                .map(|t| Circle::new((t.target[a], t.target[b]), 6, edge.stroke_width(1))),
        )
        .map_err(e)?
        .label("training target (colour: its error)")
        .legend(move |(x, y)| Circle::new((x + 10, y), 6, edge.stroke_width(1)));
    chart
        .draw_series(
            run.test
                .iter()
                .map(|t| TriangleMarker::new((t.target[a], t.target[b]), 7, fill(t))),
        )
        .map_err(e)?
        .label("test target (colour: its error)")
        .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 7, edge.filled()));
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
        .map_err(e)?
        .label("line: to the position reached")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey.stroke_width(2)));
    if with_legend {
        let (xr, yr) = (chart.x_range(), chart.y_range());
        let marks = run.train.iter().chain(&run.test).map(|t| (t.target[a], t.target[b]));
        let corner = emptiest_corner((xr.start, xr.end), (yr.start, yr.end), marks);
        legend(&mut chart, corner)?;
    }
    Ok(())
}

pub(super) fn targets<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, report: &Report) -> Res {
    root.fill(&WHITE).map_err(e)?;
    let runs: Vec<(&Series, &RunFiles)> = report
        .series
        .iter()
        .filter_map(|s| s.run.as_ref().map(|r| (s, r)))
        .collect();
    let n = runs.first().map_or(2, |(_, r)| r.n);
    let (top, clipped) = error_scale(&runs.iter().map(|(_, r)| *r).collect::<Vec<_>>());
    let (w, _) = root.dim_in_pixel();
    let (root, bar) = root.split_horizontally(w.saturating_sub(ERROR_BAR));
    if n == 2 || n == 3 {
        colour_bar(&bar, "error [mm]", top, clipped)?;
    }
    let root = &root;
    if n == 3 {
        let rows = root.split_evenly((runs.len(), 3));
        for (k, (s, run)) in runs.iter().enumerate() {
            let axes = run.axes();
            for (j, proj) in [(0, 1), (0, 2), (1, 2)].into_iter().enumerate() {
                let title = format!("{}: {}–{}", s.label, axes[proj.0], axes[proj.1]);
                target_panel(&rows[3 * k + j], &title, run, proj, top, k == 0 && j == 0)?;
            }
        }
    } else if n == 2 {
        let cols = runs.len().min(3);
        let areas = root.split_evenly((runs.len().div_ceil(3), cols));
        for (k, (s, run)) in runs.iter().enumerate() {
            target_panel(&areas[k], &s.label, run, (0, 1), top, true)?;
        }
    } else {
        root.draw(&Text::new(
            "1-D task spaces are not drawn",
            (40, 40),
            (FONT, LABEL).into_font(),
        ))
        .map_err(e)?;
    }
    Ok(())
}
