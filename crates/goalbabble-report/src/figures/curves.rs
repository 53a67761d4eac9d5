//! The learning curves: validation RMSE per epoch (logarithmic axis), and the LLM's and OARBF's
//! growth.

use super::*;

/// A series' points of the RMSE figure (samples, line, band low, band high; mm): with repetitions
/// that recorded quartiles, the median between the quartiles, else the mean ± one std.
pub(super) fn rmse_points(s: &Series) -> Vec<(f64, f64, f64, f64)> {
    s.epochs
        .iter()
        .map(|p| {
            let mm = |v: f64| v * 1e3;
            match (p.val_rmse_q1_m, p.val_rmse_median_m, p.val_rmse_q3_m) {
                (Some(lo), Some(mid), Some(hi)) if s.reps > 1 => (p.samples as f64, mm(mid), mm(lo), mm(hi)),
                _ => (
                    p.samples as f64,
                    mm(p.val_rmse_m),
                    mm(p.val_rmse_m - p.val_rmse_std_m),
                    mm(p.val_rmse_m + p.val_rmse_std_m),
                ),
            }
        })
        .filter(|p| p.1.is_finite())
        .collect()
}

/// A series with its index (its colour).
type Numbered<'a> = (usize, &'a Series);

/// Whether a series learned an OARBF (associative goal babbling): it is drawn in its own panel.
pub(super) fn is_agb(s: &Series) -> bool {
    s.epochs.iter().any(|e| e.neurons > 0)
}

/// The RMSE figure (Fig. 5) on a logarithmic axis, where an error falling from half a metre to a
/// few millimetres stays readable at every scale: goal babbling and associative goal babbling rows
/// in separate panels when a report has both (the latter judged by the OARBF's feedback queries).
pub(super) fn rmse<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, report: &Report) -> Res {
    root.fill(&WHITE).map_err(e)?;
    let all: Vec<Numbered> = report.series.iter().enumerate().collect();
    let (agb, gb): (Vec<Numbered>, Vec<Numbered>) = all.iter().partition(|(_, s)| is_agb(s));
    if agb.is_empty() || gb.is_empty() {
        let caption = format!("{}: validation RMSE", report.title);
        return rmse_panel(root, &all, &caption);
    }
    let (left, right) = root.split_horizontally(root.dim_in_pixel().0 / 2);
    rmse_panel(&left, &gb, &format!("{}: goal babbling (LLM)", report.title))?;
    rmse_panel(&right, &agb, &format!("{}: AGB (OARBF, both homes)", report.title))
}

pub(super) fn rmse_panel<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, series: &[Numbered], caption: &str) -> Res {
    let all: Vec<(f64, f64, f64, f64)> = series.iter().flat_map(|(_, s)| rmse_points(s)).collect();
    let (_, xmax) = finite_range(all.iter().map(|p| p.0));
    let (_, ymax) = finite_range(all.iter().map(|p| p.3));
    let floor = all
        .iter()
        .flat_map(|p| [p.1, p.2])
        .filter(|v| *v > 0.0)
        .fold(f64::INFINITY, f64::min);
    let floor = if floor.is_finite() { floor * 0.7 } else { 0.1 };
    let top = ymax.max(floor * 10.0) * 1.1;
    // Labels at 1, 2, 5 × 10^k within the range.
    let keys: Vec<f64> = (-3..6)
        .flat_map(|k| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(k)))
        .filter(|v| *v >= floor && *v <= top)
        .collect();
    let mut chart = ChartBuilder::on(root)
        .caption(caption, (FONT, CAPTION))
        .margin(18)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..xmax.max(1.0), (floor..top).log_scale().with_key_points(keys))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("executed samples")
        .y_desc("validation RMSE [mm], log axis")
        .y_labels(12)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .max_light_lines(2)
        .light_line_style(RGBColor(238, 238, 238))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(e)?;
    for (i, s) in series {
        let c = colour(*i);
        let p = rmse_points(s);
        if s.reps > 1 {
            let mut band: Vec<(f64, f64)> = p.iter().map(|q| (q.0, q.3)).collect();
            band.extend(p.iter().rev().map(|q| (q.0, q.2.max(floor))));
            chart
                .draw_series(std::iter::once(Polygon::new(band, c.mix(0.18).filled())))
                .map_err(e)?;
        }
        let label = if s.reps > 1 {
            format!("{} ({} reps)", s.label, s.reps)
        } else {
            s.label.clone()
        };
        chart
            .draw_series(LineSeries::new(p.iter().map(|q| (q.0, q.1)), c.stroke_width(3)))
            .map_err(e)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], c.stroke_width(3)));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

pub(super) fn growth<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, report: &Report) -> Res {
    root.fill(&WHITE).map_err(e)?;
    let get = |p: &EpochRow| (p.samples as f64, p.prototypes as f64, p.neurons as f64);
    let all: Vec<(f64, f64, f64)> = report.series.iter().flat_map(|s| s.epochs.iter().map(get)).collect();
    let (_, xmax) = finite_range(all.iter().map(|p| p.0));
    let (_, ymax) = finite_range(all.iter().flat_map(|p| [p.1, p.2]));
    let caption = format!("{}: growth of the learners", report.title);
    let mut chart = ChartBuilder::on(root)
        .caption(&caption, (FONT, CAPTION))
        .margin(18)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..xmax.max(1.0), 0.0..ymax.max(1.0) * 1.08)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("executed samples")
        .y_desc("count")
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .max_light_lines(2)
        .light_line_style(RGBColor(238, 238, 238))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(e)?;
    for (i, s) in report.series.iter().enumerate() {
        let c = colour(i);
        chart
            .draw_series(LineSeries::new(
                s.epochs.iter().map(|p| (p.samples as f64, p.prototypes as f64)),
                c.stroke_width(3),
            ))
            .map_err(e)?
            .label(format!("{}: LLM prototypes", s.label))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], c.stroke_width(3)));
        if s.epochs.iter().any(|p| p.neurons > 0) {
            // Neurons dashed-looking: drawn as dots along the line.
            chart
                .draw_series(
                    s.epochs
                        .iter()
                        .step_by((s.epochs.len() / 60).max(1))
                        .map(|p| Circle::new((p.samples as f64, p.neurons as f64), 4, c.filled())),
                )
                .map_err(e)?
                .label(format!("{}: OARBF neurons", s.label))
                .legend(move |(x, y)| Circle::new((x + 14, y), 4, c.filled()));
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}
