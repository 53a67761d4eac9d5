//! CSV cells a spreadsheet opens safely: the one place that decides how a text field that looks
//! like a formula is written and read back (used by `files` and `points`).

/// A CSV field as written: a text field that starts as a spreadsheet formula does (`=`, `+`, `-`,
/// `@`, a tab or a carriage return; a URDF joint named `=cmd|' /C calc'!A0`) gets a `'` in front,
/// which spreadsheets show as text and [`csv_uncell`] removes on reading. Numbers (`-0.5`) are
/// written as they are.
pub fn csv_cell(field: &str) -> std::borrow::Cow<'_, str> {
    let formula = field.starts_with(['=', '+', '-', '@', '\t', '\r']) && field.parse::<f64>().is_err();
    // A field that already starts with `'` gets another, so that reading gives it back unchanged.
    if formula || field.starts_with('\'') {
        format!("'{field}").into()
    } else {
        field.into()
    }
}

/// A CSV field as read: the `'` [`csv_cell`] put in front removed.
pub fn csv_uncell(field: &str) -> &str {
    field.strip_prefix('\'').unwrap_or(field)
}
