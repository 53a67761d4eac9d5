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

mod arm;
mod curves;
mod interest;
mod space;
use arm::*;
use curves::*;
use interest::*;
use space::*;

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

/// A vertical viridis colour bar over `[0, top]` labelled `label` in `area` (about 150 px wide);
/// `clipped`: values above `top` take its colour, and the label says so.
fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, label: &str, top: f64, clipped: bool) -> Res {
    let label = if clipped {
        format!("{label}, top 5 % clipped")
    } else {
        label.to_string()
    };
    let mut cb = ChartBuilder::on(area)
        .margin_top(70)
        .margin_bottom(78)
        .margin_left(25)
        .margin_right(20)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, 0.0..top)
        .map_err(e)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&|v| tick(*v))
        .y_desc(label)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, LABEL))
        .draw()
        .map_err(e)?;
    cb.draw_series((0..100).map(|k| {
        let t = k as f64 / 100.0;
        Rectangle::new([(0.0, t * top), (1.0, (t + 0.01) * top)], viridis(t + 0.005).filled())
    }))
    .map_err(e)?;
    Ok(())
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
    /// Validation RMSE over samples on a logarithmic axis, the median between the quartiles per
    /// series (mean ± std for files without quartiles), goal babbling and AGB rows in separate
    /// panels (Fig. 5).
    Rmse,
    /// Prototypes and neurons over samples.
    Growth,
    /// Training and test targets, each coloured by its error and joined to the position reached,
    /// per series, with the error's colour bar (Figs. 6, 7b; Baxter's three projections).
    Targets,
    /// The interest of every goal over the epochs (Fig. 7a, left).
    InterestMap,
    /// The goals coloured by their final interest (Fig. 7a, right).
    InterestGoals,
    /// A planar arm (or a planar URDF arm) in its learned postures, a colour per target; with an
    /// OARBF, both solutions (Fig. 4a).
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
        Kind::Rmse if report.series.iter().any(is_agb) && !report.series.iter().all(is_agb) => (2000, 750),
        Kind::Rmse | Kind::Growth | Kind::InterestMap | Kind::Postures => (1200, 750),
        Kind::Targets if n == 3 => (1500 + ERROR_BAR, 480 * with_runs),
        Kind::Targets => {
            let cols = with_runs.min(3);
            (560 * cols + ERROR_BAR, 580 * with_runs.div_ceil(3))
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
        (Kind::Rmse, _) => rmse(root, report),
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
    // Each figure is recorded in the folder's manifest, drawn to a temporary file and renamed.
    let keep = |name: &str| -> Result<(std::path::PathBuf, std::path::PathBuf), ReportError> {
        goalbabble_lab::files::manifest::record(dir, name)?;
        let path = dir.join(name);
        let tmp = goalbabble_lab::files::temp_path(&path);
        // Created here first, so that a folder that cannot be written is said in words (the
        // drawing backends report it as a debug dump).
        std::fs::File::create(&tmp).map_err(|e| draw_err(format!("cannot write {}: {e}", path.display())))?;
        Ok((tmp, path))
    };
    let rename = |(tmp, path): &(std::path::PathBuf, std::path::PathBuf)| {
        std::fs::rename(tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(tmp);
            draw_err(format!("cannot write {}: {e}", path.display()))
        })
    };
    // A drawing that failed leaves no temporary file; one that worked takes its name.
    let finish = |paths: &(std::path::PathBuf, std::path::PathBuf), drawn: Result<(), String>| {
        drawn.map_err(|m| {
            let _ = std::fs::remove_file(&paths.0);
            draw_err(m)
        })?;
        rename(paths)
    };
    let png_paths = keep(&png)?;
    finish(
        &png_paths,
        draw_out(BitMapBackend::new(&png_paths.0, size).into_drawing_area(), report, fig),
    )?;
    let svg_paths = keep(&svg)?;
    finish(
        &svg_paths,
        draw_out(SVGBackend::new(&svg_paths.0, size).into_drawing_area(), report, fig),
    )?;
    Ok((fig.title.clone(), png, svg))
}

/// [`draw`] into `root`, then written out; the drawing area is dropped (its file closed) on return.
fn draw_out<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, report: &Report, fig: &Figure) -> Result<(), String> {
    draw(&root, report, fig)
        .map_err(|x| x.0)
        .and_then(|_| root.present().map_err(|x| x.to_string()))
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
        whole("rmse", &rmse_title, Kind::Rmse),
        whole(
            "growth",
            "LLM prototypes and OARBF neurons over executed samples",
            Kind::Growth,
        ),
    ];
    if report.series.iter().any(|s| s.run.is_some()) {
        figs.push(whole(
            "targets",
            "Training and test targets, each coloured by its error and joined to the position reached",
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
        if drawable(run) {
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
