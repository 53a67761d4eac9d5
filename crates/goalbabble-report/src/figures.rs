//! The figures, each as PNG and SVG, drawn with plotters and an embedded font (Noto Sans; no
//! system font library). Colours are the Okabe–Ito palette (colour-blind safe) and, for the heat
//! map, viridis. Sizes are fixed per figure (see [`size_of`]) so that tests can check them.

use std::path::Path;
use std::sync::Once;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use goalbabble_lab::config::RawBody;
use goalbabble_lab::files::epochs::EpochRow;
use goalbabble_lab::files::queries::QueryRow;
use goalbabble_lab::files::targets::TargetRow;

use super::{Report, ReportError, RunFiles, Series};

/// The Okabe–Ito palette without its yellow (too light on white), black last.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(230, 159, 0),   // orange
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(0, 0, 0),       // black
];

const FONT: &str = "sans-serif";
const CAPTION: u32 = 30;
const LABEL: u32 = 22;
const TICK: u32 = 18;

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Viridis at `t ∈ [0, 1]` (piecewise linear through nine stops).
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * 8.0;
    let i = (x.floor() as usize).min(7);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |u: u8, v: u8| (u as f64 + f * (v as f64 - u as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is valid; should registration fail, text falls back to nothing drawn
        // rather than a crash.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, notosans::REGULAR_TTF);
    });
}

/// Why plotters could not draw a figure (its message: plotters' errors depend on the backend).
#[derive(Debug, Clone, PartialEq)]
struct DrawError(String);

type Res = Result<(), DrawError>;

/// A tick label: integers without decimals, others with up to three significant digits.
pub fn tick(v: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    if (v - v.round()).abs() < 1e-9 * v.abs().max(1.0) && v.abs() >= 1.0 {
        return format!("{:.0}", v);
    }
    let digits = (2 - v.abs().max(1e-12).log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

fn e<E: std::fmt::Display>(x: E) -> DrawError {
    DrawError(x.to_string())
}

/// Every figure kind, with its file stem's form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Validation RMSE over samples, the median between the quartiles per series (mean ± std for
    /// files without quartiles), goal babbling and AGB rows in separate panels (Fig. 5).
    Rmse {
        /// Logarithmic RMSE axis.
        log: bool,
    },
    /// Prototypes and neurons over samples.
    Growth,
    /// Training and test targets and the positions reached, per series (Figs. 6, 7b; Baxter's
    /// three projections).
    Targets,
    /// The interest of every goal over the epochs (Fig. 7a, left).
    InterestMap,
    /// The goals coloured by their final interest (Fig. 7a, right).
    InterestGoals,
    /// A planar arm in its learned postures; with an OARBF, both solutions (Fig. 4a).
    Arm,
    /// Joint-space postures of both AGB solutions for the same targets (any arm).
    Postures,
}

/// Pixel size of a figure of `kind` for `report` (PNG pixels; the SVG's width and height).
pub fn size_of(kind: Kind, report: &Report) -> (u32, u32) {
    let n = report
        .series
        .iter()
        .find_map(|s| s.run.as_ref().map(|r| r.n))
        .unwrap_or(2);
    let with_runs = report.series.iter().filter(|s| s.run.is_some()).count().max(1) as u32;
    match kind {
        Kind::Rmse { .. } if report.series.iter().any(is_agb) && !report.series.iter().all(is_agb) => (2000, 750),
        Kind::Rmse { .. } | Kind::Growth | Kind::InterestMap | Kind::Postures => (1200, 750),
        Kind::Targets if n == 3 => (1500, 480 * with_runs),
        Kind::Targets => {
            let cols = with_runs.min(3);
            (560 * cols, 580 * with_runs.div_ceil(3))
        }
        Kind::InterestGoals if n == 3 => (1500, 520),
        Kind::InterestGoals => (760, 640),
        Kind::Arm => {
            // One panel per OARBF start (one for the LLM alone), each about as wide as tall.
            let panels = report.series.iter().find_map(|s| s.run.as_ref()).map_or(1, |r| {
                let mut starts: Vec<usize> = r.queries.iter().map(|q| q.start).collect();
                starts.sort_unstable();
                starts.dedup();
                starts.len().max(1)
            }) as u32;
            (640 * panels, 640)
        }
    }
}

/// One figure to draw: its kind and, for per-series figures, the series and its run.
struct Figure<'a> {
    stem: String,
    title: String,
    kind: Kind,
    series: Option<(&'a Series, &'a RunFiles)>,
}

/// Draws `fig` on `root` (any backend).
fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, report: &Report, fig: &Figure) -> Res {
    match (fig.kind, fig.series) {
        (Kind::Rmse { log }, _) => rmse(root, report, log),
        (Kind::Growth, _) => growth(root, report),
        (Kind::Targets, _) => targets(root, report),
        (Kind::InterestMap, Some((s, run))) => interest_map(root, s, run),
        (Kind::InterestGoals, Some((s, run))) => interest_goals(root, s, run),
        (Kind::Arm, Some((s, run))) => arm(root, s, run),
        (Kind::Postures, Some((s, run))) => postures(root, s, run),
        (kind, None) => Err(DrawError(format!("{kind:?} needs a run"))),
    }
}

/// Writes `fig` as `dir/STEM.png` and `dir/STEM.svg`.
fn render(dir: &Path, report: &Report, fig: &Figure) -> Result<(String, String, String), ReportError> {
    let (png, svg) = (format!("{}.png", fig.stem), format!("{}.svg", fig.stem));
    let size = size_of(fig.kind, report);
    let draw_err = |m: String| ReportError::Draw {
        file: png.clone(),
        message: m,
    };
    let (png_path, svg_path) = (dir.join(&png), dir.join(&svg));
    {
        let root = BitMapBackend::new(&png_path, size).into_drawing_area();
        draw(&root, report, fig).map_err(|x| draw_err(x.0))?;
        root.present().map_err(|x| draw_err(x.to_string()))?;
    }
    {
        let root = SVGBackend::new(&svg_path, size).into_drawing_area();
        draw(&root, report, fig).map_err(|x| draw_err(x.0))?;
        root.present().map_err(|x| draw_err(x.to_string()))?;
    }
    Ok((fig.title.clone(), png, svg))
}

/// Draws every figure the report's files allow into `dir`; returns (title, PNG, SVG) of each.
pub fn draw_all(report: &Report, dir: &Path) -> Result<Vec<(String, String, String)>, ReportError> {
    register_font();
    let whole = |stem: &str, title: &str, kind: Kind| Figure {
        stem: stem.into(),
        title: title.into(),
        kind,
        series: None,
    };
    let mut reps: Vec<usize> = report.series.iter().map(|s| s.reps).collect();
    reps.sort_unstable();
    reps.dedup();
    let rmse_title = match reps[..] {
        [1] | [] => "Validation RMSE over executed samples".to_string(),
        [n] => format!("Validation RMSE over executed samples (median and quartiles over {n} repetitions)"),
        _ => {
            "Validation RMSE over executed samples (median and quartiles over the repetitions of each row)".to_string()
        }
    };
    let mut figs = vec![
        whole("rmse", &rmse_title, Kind::Rmse { log: false }),
        whole(
            "rmse_log",
            "Validation RMSE, logarithmic axis",
            Kind::Rmse { log: true },
        ),
        whole(
            "growth",
            "LLM prototypes and OARBF neurons over executed samples",
            Kind::Growth,
        ),
    ];
    if report.series.iter().any(|s| s.run.is_some()) {
        figs.push(whole(
            "targets",
            "Training targets, test targets and the positions reached",
            Kind::Targets,
        ));
    }
    for s in &report.series {
        let Some(run) = &s.run else { continue };
        let suffix = if report.series.len() > 1 {
            format!("_{}", s.key)
        } else {
            String::new()
        };
        let mut per = |stem: &str, title: &str, kind: Kind| {
            figs.push(Figure {
                stem: format!("{stem}{suffix}"),
                title: format!("{title}: {}", s.label),
                kind,
                series: Some((s, run)),
            })
        };
        if run.interest.as_ref().is_some_and(|i| !i.is_empty()) {
            per("interest", "Interest of every goal over the epochs", Kind::InterestMap);
            per(
                "interest_goals",
                "Goals coloured by their final interest",
                Kind::InterestGoals,
            );
        }
        if let Some(RawBody::Planar { .. }) = &run.body {
            per("arm", "The arm in its learned postures", Kind::Arm);
        } else if !run.queries.is_empty() {
            per("postures", "Both solutions in joint space", Kind::Postures);
        }
    }
    figs.iter().map(|f| render(dir, report, f)).collect()
}

fn finite_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 0.5, hi + 0.5);
    }
    (lo, hi)
}

/// A series' points of the RMSE figure (samples, line, band low, band high; mm): with repetitions
/// that recorded quartiles, the median between the quartiles, else the mean ± one std.
fn rmse_points(s: &Series) -> Vec<(f64, f64, f64, f64)> {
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
fn is_agb(s: &Series) -> bool {
    s.epochs.iter().any(|e| e.neurons > 0)
}

/// The RMSE figure (Fig. 5): goal babbling and associative goal babbling rows in separate panels
/// when a report has both (the latter judged by the OARBF's feedback queries).
fn rmse<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, report: &Report, log: bool) -> Res {
    root.fill(&WHITE).map_err(e)?;
    let all: Vec<Numbered> = report.series.iter().enumerate().collect();
    let (agb, gb): (Vec<Numbered>, Vec<Numbered>) = all.iter().partition(|(_, s)| is_agb(s));
    if agb.is_empty() || gb.is_empty() {
        let caption = format!("{}: validation RMSE", report.title);
        return rmse_panel(root, &all, log, &caption);
    }
    let (left, right) = root.split_horizontally(root.dim_in_pixel().0 / 2);
    rmse_panel(&left, &gb, log, &format!("{}: goal babbling (LLM)", report.title))?;
    rmse_panel(&right, &agb, log, &format!("{}: AGB (OARBF, both homes)", report.title))
}

fn rmse_panel<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, series: &[Numbered], log: bool, caption: &str) -> Res {
    let all: Vec<(f64, f64, f64, f64)> = series.iter().flat_map(|(_, s)| rmse_points(s)).collect();
    let (_, xmax) = finite_range(all.iter().map(|p| p.0));
    let (ymin, ymax) = finite_range(all.iter().map(|p| p.3));
    let floor = all
        .iter()
        .flat_map(|p| [p.1, p.2])
        .filter(|v| *v > 0.0)
        .fold(f64::INFINITY, f64::min);
    let floor = if floor.is_finite() { floor * 0.7 } else { 0.1 };
    let mut b = ChartBuilder::on(root);
    b.caption(caption, (FONT, CAPTION))
        .margin(18)
        .x_label_area_size(60)
        .y_label_area_size(90);
    let x_desc = "executed samples";
    let y_desc = "validation RMSE [mm]";
    macro_rules! body {
        ($chart:expr, $low:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_desc)
                .y_desc(y_desc)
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
                    band.extend(p.iter().rev().map(|q| (q.0, ($low)(q.2))));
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
            legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }};
    }
    if log {
        let top = ymax.max(floor * 10.0) * 1.1;
        // Labels at 1, 2, 5 × 10^k within the range.
        let keys: Vec<f64> = (-3..6)
            .flat_map(|k| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(k)))
            .filter(|v| *v >= floor && *v <= top)
            .collect();
        let chart = b
            .build_cartesian_2d(0.0..xmax.max(1.0), (floor..top).log_scale().with_key_points(keys))
            .map_err(e)?;
        body!(chart, |v: f64| v.max(floor));
    } else {
        let chart = b
            .build_cartesian_2d(0.0..xmax.max(1.0), 0.0f64.min(ymin)..ymax * 1.05)
            .map_err(e)?;
        body!(chart, |v: f64| v.max(0.0));
    }
    Ok(())
}

fn growth<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, report: &Report) -> Res {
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

/// Margin, x-label height and y-label width of every spatial panel (pixels).
const PANEL_MARGIN: u32 = 12;
const PANEL_X_LABELS: u32 = 55;
const PANEL_Y_LABELS: u32 = 75;

/// Ranges around the box `(x0, x1) × (y0, y1)` (with a 10 % margin) that a `width` × `height`
/// pixel plot shows at one scale on both axes: the same pixels per metre on x and y.
fn equal_scale_ranges(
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
fn square_chart<'a, DB: DrawingBackend>(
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
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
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
fn target_panel<DB: DrawingBackend>(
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

fn targets<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, report: &Report) -> Res {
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

/// Averages `rows` (epochs × goals) into at most `max` epoch columns.
fn bin_epochs(rows: &[Vec<f64>], max: usize) -> Vec<(usize, usize, Vec<f64>)> {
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

fn interest_map<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: &Series, run: &RunFiles) -> Res {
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
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(70)
        .margin_bottom(78)
        .margin_right(20)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(e)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_formatter(&|v| tick(*v))
        .y_desc("interest")
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .draw()
        .map_err(e)?;
    cb.draw_series((0..100).map(|k| {
        let t = k as f64 / 100.0;
        Rectangle::new([(0.0, t), (1.0, t + 0.01)], viridis(t + 0.005).filled())
    }))
    .map_err(e)?;
    Ok(())
}

fn interest_goals<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: &Series, run: &RunFiles) -> Res {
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

/// The joint positions of a planar arm (`RawBody::Planar`) in posture `q`.
fn planar_points(body: &RawBody, q: &[f64]) -> Option<Vec<(f64, f64)>> {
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

/// Up to `k` indices spread evenly over `0..len`.
fn spread(len: usize, k: usize) -> Vec<usize> {
    if len == 0 {
        return vec![];
    }
    let k = k.min(len);
    (0..k).map(|i| i * len / k).collect()
}

/// A target's index and the posture drawn for it.
type Posture = (usize, Vec<f64>);

fn arm<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: &Series, run: &RunFiles) -> Res {
    root.fill(&WHITE).map_err(e)?;
    let Some(body) = &run.body else { return Ok(()) };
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
            for p in planar_points(body, q).unwrap_or_default() {
                xs.push(p.0);
                ys.push(p.1);
            }
            xs.push(run.train[*i].target[0]);
            ys.push(run.train[*i].target[1]);
        }
    }
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (k, (area, (title, qs))) in areas.iter().zip(&panels).enumerate() {
        let title = format!("{}: {title}", s.label);
        let frame = xs.iter().copied().zip(ys.iter().copied());
        let mut chart = square_chart(area, &title, frame, ("x [m]", "y [m]"))?;
        let c = colour(k);
        for (j, (i, q)) in qs.iter().enumerate() {
            if let Some(pts) = planar_points(body, q) {
                let line = chart
                    .draw_series(LineSeries::new(pts.clone(), c.stroke_width(3)))
                    .map_err(e)?;
                if j == 0 {
                    line.label("learned posture (links and joints)")
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], c.stroke_width(3)));
                }
                chart
                    .draw_series(pts.iter().map(|p| Circle::new(*p, 3, c.filled())))
                    .map_err(e)?;
            }
            let t = &run.train[*i].target;
            let cross = chart
                .draw_series(std::iter::once(Cross::new((t[0], t[1]), 7, BLACK.stroke_width(2))))
                .map_err(e)?;
            if j == 0 {
                cross
                    .label("its training target")
                    .legend(|(x, y)| Cross::new((x + 14, y), 7, BLACK.stroke_width(2)));
            }
        }
        if !qs.is_empty() {
            legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
        }
    }
    Ok(())
}

fn postures<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: &Series, run: &RunFiles) -> Res {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Pixels per metre on x and y of a spatial panel of `size` around `points`.
    fn scales(size: (u32, u32), points: &[(f64, f64)]) -> (f64, f64) {
        register_font();
        let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        let chart = square_chart(&root, "panel", points.iter().copied(), ("x [m]", "y [m]")).unwrap();
        // Over the whole plot, so that rounding to pixels is below 1 %.
        let (x, y) = (chart.x_range(), chart.y_range());
        let (a, b) = (
            chart.backend_coord(&(x.start, y.start)),
            chart.backend_coord(&(x.end, y.end)),
        );
        (
            (b.0 - a.0) as f64 / (x.end - x.start),
            (a.1 - b.1) as f64 / (y.end - y.start),
        )
    }

    #[test]
    fn spatial_panels_have_equal_scales_on_both_axes() {
        // A wide arm in a wide figure, a tall one in a narrow figure, a single point.
        for (size, pts) in [
            ((1200, 640), vec![(-1.0, 0.0), (1.0, 0.4)]),
            ((560, 900), vec![(0.0, -0.3), (0.2, 0.9)]),
            ((640, 640), vec![(0.5, 0.5)]),
        ] {
            let (sx, sy) = scales(size, &pts);
            assert!(sx > 0.0 && (sx - sy).abs() <= 0.01 * sx, "{size:?}: {sx} vs {sy} px/m");
        }
    }

    #[test]
    fn equal_scale_ranges_cover_the_points() {
        let ((x0, x1), (y0, y1)) = equal_scale_ranges((0.0, 2.0), (0.0, 0.5), (1000.0, 500.0));
        assert!(x0 < 0.0 && x1 > 2.0 && y0 < 0.0 && y1 > 0.5);
        assert!(((x1 - x0) / (y1 - y0) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick(120.0), "120");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(1.5), "1.5");
        assert_eq!(tick(0.0125), "0.0125");
    }

    #[test]
    fn viridis_ends_and_clamps() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
    }

    #[test]
    fn epochs_are_binned_by_their_means() {
        let rows: Vec<Vec<f64>> = (0..10).map(|e| vec![e as f64, 1.0]).collect();
        let b = bin_epochs(&rows, 4);
        assert_eq!(b.len(), 4);
        assert_eq!((b[0].0, b[0].1), (0, 3));
        assert!((b[0].2[0] - 1.0).abs() < 1e-12);
        assert_eq!(b[3].1, 10);
    }
}
