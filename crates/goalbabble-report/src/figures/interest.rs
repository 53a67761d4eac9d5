//! The interest figures: each goal's interest per epoch as a map, and the goals chosen.

use super::*;

/// Averages `rows` (epochs × goals) into at most `max` epoch columns.
pub(super) fn bin_epochs(rows: &[Vec<f64>], max: usize) -> Vec<(usize, usize, Vec<f64>)> {
    let per = rows.len().div_ceil(max.max(1)).max(1);
    rows.chunks(per)
        .enumerate()
        .map(|(k, chunk)| {
            let goals = chunk.iter().map(Vec::len).max().unwrap_or(0);
            let mean: Vec<f64> = (0..goals)
                .map(|g| {
                    let v: Vec<f64> = chunk
                        .iter()
                        .filter_map(|r| r.get(g))
                        .copied()
                        .filter(|v| v.is_finite())
                        .collect();
                    v.iter().sum::<f64>() / v.len().max(1) as f64
                })
                .collect();
            (k * per, k * per + chunk.len(), mean)
        })
        .collect()
}

pub(super) fn interest_map<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: &Series, run: &RunFiles) -> Res {
    root.fill(&WHITE).map_err(e)?;
    let rows = run.interest.as_deref().unwrap_or(&[]);
    let goals = rows.iter().map(Vec::len).max().unwrap_or(1);
    let bins = bin_epochs(rows, 120);
    let epochs = rows.len();
    let (w, _) = root.dim_in_pixel();
    let (main, bar) = root.split_horizontally(w.saturating_sub(150));
    let caption = format!("{}: interest of every goal", s.label);
    let mut chart = ChartBuilder::on(&main)
        .caption(&caption, (FONT, CAPTION))
        .margin(18)
        .x_label_area_size(60)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..epochs.max(1) as f64, 0.0..goals as f64)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .x_desc("epoch")
        .y_desc("goal (training targets in order, then home)")
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .draw()
        .map_err(e)?;
    chart
        .draw_series(bins.iter().flat_map(|(a, b, vals)| {
            vals.iter().enumerate().map(move |(g, v)| {
                Rectangle::new(
                    [(*a as f64, g as f64), (*b as f64, g as f64 + 1.0)],
                    viridis(*v).filled(),
                )
            })
        }))
        .map_err(e)?;
    colour_bar(&bar, "interest", 1.0, false)?;
    Ok(())
}

pub(super) fn interest_goals<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: &Series, run: &RunFiles) -> Res {
    root.fill(&WHITE).map_err(e)?;
    let last: &[f64] = run.interest.as_ref().and_then(|i| i.last()).map_or(&[], Vec::as_slice);
    let projections: Vec<(usize, usize)> = if run.n == 3 {
        vec![(0, 1), (0, 2), (1, 2)]
    } else {
        vec![(0, 1)]
    };
    let areas = root.split_evenly((1, projections.len()));
    let axes = run.axes();
    for (area, (a, b)) in areas.iter().zip(projections) {
        let title = format!("{}: interest at the end ({}–{})", s.label, axes[a], axes[b]);
        let (xd, yd) = (format!("{} [m]", axes[a]), format!("{} [m]", axes[b]));
        let pts = run.train.iter().map(|t| (t.target[a], t.target[b]));
        let mut chart = square_chart(area, &title, pts, (&xd, &yd))?;
        chart
            .draw_series(run.train.iter().enumerate().map(|(i, t)| {
                let v = last.get(i).copied().unwrap_or(0.0);
                Circle::new((t.target[a], t.target[b]), 9, viridis(v).filled())
            }))
            .map_err(e)?;
        chart
            .draw_series(
                run.train
                    .iter()
                    .map(|t| Circle::new((t.target[a], t.target[b]), 9, RGBColor(60, 60, 60).stroke_width(1))),
            )
            .map_err(e)?;
    }
    Ok(())
}
