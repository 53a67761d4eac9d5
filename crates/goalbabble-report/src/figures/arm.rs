//! The arm figures: a planar arm's postures at its goals, and the joint postures over the run.

use super::*;

/// The joint positions of a planar arm (`RawBody::Planar`) in posture `q`.
pub(super) fn planar_points(body: &RawBody, q: &[f64]) -> Option<Vec<(f64, f64)>> {
    let RawBody::Planar {
        link_length,
        base_angle,
        ..
    } = body
    else {
        return None;
    };
    let links = link_length.expand(q.len(), "body.link_length").ok()?;
    let mut pts = vec![(0.0, 0.0)];
    let (mut x, mut y, mut phi) = (0.0, 0.0, *base_angle);
    for (l, qi) in links.iter().zip(q) {
        phi += qi;
        x += l * phi.cos();
        y += l * phi.sin();
        pts.push((x, y));
    }
    Some(pts)
}

/// `v` rounded to two decimals (a target's coordinates in a legend).
fn round2(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

/// The points of the arm in posture `q` in its task plane: a planar arm's joints, or a planar
/// URDF arm's root, joint origins and hand projected onto its two task coordinates.
pub(super) fn arm_points(run: &RunFiles, q: &[f64]) -> Option<Vec<(f64, f64)>> {
    if let Some(body @ RawBody::Planar { .. }) = &run.body {
        return planar_points(body, q);
    }
    let (chain, [a, b]) = run.planar_chain.as_ref()?;
    Some(chain.joint_positions(q)?.iter().map(|p| (p[*a], p[*b])).collect())
}

/// Whether the arm figure can draw this run's arm: a planar arm, or a planar URDF arm whose file
/// was found.
pub(super) fn drawable(run: &RunFiles) -> bool {
    matches!(run.body, Some(RawBody::Planar { .. })) || run.planar_chain.is_some()
}

/// Up to `k` indices spread evenly over `0..len`.
pub(super) fn spread(len: usize, k: usize) -> Vec<usize> {
    if len == 0 {
        return vec![];
    }
    let k = k.min(len);
    (0..k).map(|i| i * len / k).collect()
}

/// A target's index and the posture drawn for it.
type Posture = (usize, Vec<f64>);

pub(super) fn arm<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: &Series, run: &RunFiles) -> Res {
    root.fill(&WHITE).map_err(e)?;
    if !drawable(run) {
        return Ok(());
    }
    let axes = run.axes();
    let (xd, yd) = (format!("{} [m]", axes[0]), format!("{} [m]", axes[1]));
    // Postures per panel: with an OARBF, one panel per start (the same targets); else the LLM's.
    let picks = spread(run.train.len(), 6);
    let mut panels: Vec<(String, Vec<Posture>)> = Vec::new();
    let starts: Vec<usize> = {
        let mut v: Vec<usize> = run
            .queries
            .iter()
            .filter(|q| q.set == "train")
            .map(|q| q.start)
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    if starts.is_empty() {
        panels.push((
            "LLM postures".into(),
            picks.iter().map(|&i| (i, run.train[i].q.clone())).collect(),
        ));
    } else {
        for st in &starts {
            let qs: Vec<(usize, Vec<f64>)> = run
                .queries
                .iter()
                .filter(|q: &&QueryRow| q.set == "train" && q.start == *st && picks.contains(&q.target))
                .map(|q| (q.target, q.q.clone()))
                .collect();
            panels.push((format!("OARBF from home {}", st + 1), qs));
        }
    }
    // One frame for all panels: every joint drawn and every target, equal scales.
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for (_, qs) in &panels {
        for (i, q) in qs {
            for p in arm_points(run, q).unwrap_or_default() {
                xs.push(p.0);
                ys.push(p.1);
            }
            xs.push(run.train[*i].target[0]);
            ys.push(run.train[*i].target[1]);
        }
    }
    let (x0, x1) = finite_range(xs.iter().copied());
    let (y0, y1) = finite_range(ys.iter().copied());
    let span = (x1 - x0).max(y1 - y0);
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (k, (area, (title, qs))) in areas.iter().zip(&panels).enumerate() {
        let title = format!("{}: {title}", s.label);
        let frame = xs.iter().copied().zip(ys.iter().copied());
        let mut chart = square_chart(area, &title, frame, (&xd, &yd))?;
        // Each target and its posture in a colour of their own, the same in every panel.
        for (i, q) in qs {
            let c = colour(picks.iter().position(|p| p == i).unwrap_or(0));
            let t = &run.train[*i].target;
            if let Some(pts) = arm_points(run, q) {
                chart
                    .draw_series(LineSeries::new(pts.clone(), c.stroke_width(3)))
                    .map_err(e)?
                    .label(format!("posture for ({}, {})", tick(round2(t[0])), tick(round2(t[1]))))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], c.stroke_width(3)));
                chart
                    .draw_series(pts.iter().map(|p| Circle::new(*p, 3, c.filled())))
                    .map_err(e)?;
            }
            chart
                .draw_series(std::iter::once(Cross::new((t[0], t[1]), 8, c.stroke_width(3))))
                .map_err(e)?;
        }
        // The base, and what the crosses are.
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(-0.02 * span, -0.02 * span), (0.02 * span, 0.02 * span)],
                BLACK.filled(),
            )))
            .map_err(e)?
            .label("base; ×: the posture's training target")
            .legend(|(x, y)| Rectangle::new([(x + 8, y - 5), (x + 18, y + 5)], BLACK.filled()));
        // One legend (the colours are the same in every panel), where it hides least.
        if k == 0 && !qs.is_empty() {
            let (xr, yr) = (chart.x_range(), chart.y_range());
            let marks = qs.iter().flat_map(|(_, q)| arm_points(run, q).unwrap_or_default());
            let corner = emptiest_corner((xr.start, xr.end), (yr.start, yr.end), marks);
            legend(&mut chart, corner)?;
        }
    }
    Ok(())
}

pub(super) fn postures<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: &Series, run: &RunFiles) -> Res {
    root.fill(&WHITE).map_err(e)?;
    let m = run.queries.first().map_or(1, |q| q.q.len());
    let picks = spread(run.train.len(), 8);
    let chosen: Vec<&QueryRow> = run
        .queries
        .iter()
        .filter(|q| q.set == "train" && picks.contains(&q.target))
        .collect();
    let (y0, y1) = finite_range(chosen.iter().flat_map(|q| q.q.iter().copied()));
    let caption = format!("{}: postures of the same targets from each home", s.label);
    let mut chart = ChartBuilder::on(root)
        .caption(&caption, (FONT, CAPTION))
        .margin(18)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(0.8..m as f64 + 0.2, y0 - 0.1..y1 + 0.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("joint")
        .y_desc("joint angle [rad]")
        .x_labels(m)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .max_light_lines(2)
        .light_line_style(RGBColor(238, 238, 238))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(e)?;
    let mut labelled = std::collections::BTreeSet::new();
    for q in &chosen {
        let c = colour(q.start);
        let series = chart
            .draw_series(LineSeries::new(
                q.q.iter().enumerate().map(|(j, v)| (j as f64 + 1.0, *v)),
                c.stroke_width(if q.consistent { 3 } else { 1 }),
            ))
            .map_err(e)?;
        if labelled.insert(q.start) {
            series
                .label(format!("from home {}", q.start + 1))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], c.stroke_width(3)));
        }
    }
    for (k, h) in run.homes.iter().enumerate() {
        let c = colour(k);
        chart
            .draw_series(
                h.iter()
                    .enumerate()
                    .map(|(j, v)| Circle::new((j as f64 + 1.0, *v), 7, c.filled())),
            )
            .map_err(e)?
            .label(format!("home posture {}", k + 1))
            .legend(move |(x, y)| Circle::new((x + 14, y), 7, c.filled()));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}
