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

/// One scatter panel of the projection `(a, b)` of targets and reached positions.
pub(super) fn target_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    run: &RunFiles,
    (a, b): (usize, usize),
) -> Res {
    let pts = run
        .train
        .iter()
        .chain(&run.test)
        .flat_map(|t: &TargetRow| [(t.target[a], t.target[b]), (t.reached[a], t.reached[b])]);
    let axes = run.axes();
    let (xd, yd) = (format!("{} [m]", axes[a]), format!("{} [m]", axes[b]));
    let mut chart = square_chart(area, title, pts, (&xd, &yd))?;
    let grey = RGBColor(150, 150, 150);
    let lines = run
        .train
        .iter()
        .chain(&run.test)
        .map(|t| PathElement::new(vec![(t.target[a], t.target[b]), (t.reached[a], t.reached[b])], grey));
    chart.draw_series(lines).map_err(e)?;
    let (train_c, test_c, reached_c) = (PALETTE[0], PALETTE[2], PALETTE[3]);
    chart
        .draw_series(
            run.train
                .iter()
                .map(|t| Circle::new((t.target[a], t.target[b]), 6, train_c.stroke_width(2))),
        )
        .map_err(e)?
        .label("training target")
        .legend(move |(x, y)| Circle::new((x + 10, y), 6, train_c.stroke_width(2)));
    chart
        .draw_series(
            run.test
                .iter()
                .map(|t| Cross::new((t.target[a], t.target[b]), 5, test_c.stroke_width(2))),
        )
        .map_err(e)?
        .label("test target")
        .legend(move |(x, y)| Cross::new((x + 10, y), 5, test_c.stroke_width(2)));
    chart
        .draw_series(
            run.train
                .iter()
                .chain(&run.test)
                .map(|t| Circle::new((t.reached[a], t.reached[b]), 3, reached_c.filled())),
        )
        .map_err(e)?
        .label("reached")
        .legend(move |(x, y)| Circle::new((x + 10, y), 3, reached_c.filled()));
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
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
    if n == 3 {
        let rows = root.split_evenly((runs.len(), 3));
        for (k, (s, run)) in runs.iter().enumerate() {
            let axes = run.axes();
            for (j, proj) in [(0, 1), (0, 2), (1, 2)].into_iter().enumerate() {
                let title = format!("{}: {}–{}", s.label, axes[proj.0], axes[proj.1]);
                target_panel(&rows[3 * k + j], &title, run, proj)?;
            }
        }
    } else if n == 2 {
        let cols = runs.len().min(3);
        let areas = root.split_evenly((runs.len().div_ceil(3), cols));
        for (k, (s, run)) in runs.iter().enumerate() {
            target_panel(&areas[k], &s.label, run, (0, 1))?;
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
