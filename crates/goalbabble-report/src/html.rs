//! `index.html`: the summary table and every figure of a result folder, one self-contained page
//! (no scripts, no external files besides the figures next to it), viewable offline.

use std::path::{Path, PathBuf};

use super::{Report, ReportError};

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Writes `dir/index.html` for `report` with `figures` (title, PNG, SVG); returns its path.
pub fn write(report: &Report, figures: &[(String, String, String)], dir: &Path) -> Result<PathBuf, ReportError> {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!("<title>goalbabble: {}</title>\n", escape(&report.title)));
    h.push_str(
        "<style>body{font-family:sans-serif;max-width:1300px;margin:2em auto;padding:0 1em;color:#222}\
         table{border-collapse:collapse;margin:1em 0 .3em;font-size:.92em}td,th{border:1px solid #bbb;padding:4px 7px}\
         th{background:#eee;text-align:center;vertical-align:bottom}td{text-align:right}td:first-child{text-align:left}\
         .note{font-size:.9em;color:#444;margin:0 0 1.5em}figure{margin:2em 0}img{max-width:100%;border:1px solid #ddd}\
         figcaption{font-size:1.05em;margin:.4em 0}</style>\n</head>\n<body>\n",
    );
    h.push_str(&format!("<h1>goalbabble: {}</h1>\n", escape(&report.title)));
    h.push_str(&format!(
        "<p>Results in <code>{}</code>, drawn by goalbabble {} from its result files.</p>\n",
        escape(&report.dir.display().to_string()),
        env!("CARGO_PKG_VERSION")
    ));
    if let Some((head, rows)) = report.table.split_first() {
        h.push_str("<table>\n<tr>");
        for c in head {
            h.push_str(&format!("<th>{}</th>", escape(c)));
        }
        h.push_str("</tr>\n");
        for r in rows {
            h.push_str("<tr>");
            for c in r {
                h.push_str(&format!("<td>{}</td>", escape(c)));
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</table>\n");
    }
    if let Some(note) = &report.note {
        h.push_str(&format!("<p class=\"note\">{}</p>\n", escape(note)));
    }
    for (title, png, svg) in figures {
        h.push_str(&format!(
            "<figure>\n<figcaption>{} (<a href=\"{}\">SVG</a>)</figcaption>\n<img src=\"{}\" alt=\"{}\">\n</figure>\n",
            escape(title),
            escape(svg),
            escape(png),
            escape(title)
        ));
    }
    h.push_str("</body>\n</html>\n");
    goalbabble_lab::files::write_result(dir, "index.html", h.as_bytes())?;
    let path = dir.join("index.html");
    Ok(path)
}
