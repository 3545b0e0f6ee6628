//! A recorded data set read from CSV text: named numeric columns, one row per sample.
//!
//! # The format
//! - An optional block of `#` comment lines and blank lines, then **one header row** of column
//!   names, then one row per sample. Comment and blank lines may appear anywhere and are skipped.
//!   A comment of the form `… sampling period 0.1 s …` (what the page's CSV export writes) is
//!   read as the suggested sampling period.
//! - The delimiter is a comma, a semicolon or a tab, detected from the header (see
//!   [`Delimiter::detect`]); it can be given explicitly when the header is ambiguous.
//! - Fields may be quoted with `"` (RFC 4180 \[RFC4180\]: `""` inside quotes is one quote; a
//!   delimiter inside quotes is text). A quoted field cannot span lines.
//! - Numbers are decimal (`1.5`, `-2e-3`, `+7`); with a semicolon or tab delimiter a decimal comma
//!   (`1,5`) is read too, and the report says so. `nan`, `inf` and overflowing numbers are refused.
//! - An **empty cell** is a missing value: it is allowed anywhere (the page's export leaves the
//!   inputs of its last row empty) and refused only when a computation needs it, naming its line
//!   and column. Empty cells after the last column are ignored.
//! - Limits: [`MAX_BYTES`], [`MAX_ROWS`], [`MAX_COLUMNS`], [`MAX_CELLS`].
//!
//! Every error names the file, the **line and column (both 1-based)** and the offending text
//! (shortened to [`SHOWN_CHARS`] characters).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Largest text accepted, in bytes (20 MiB).
pub const MAX_BYTES: usize = 20 * 1024 * 1024;
/// Most data rows accepted.
pub const MAX_ROWS: usize = 200_000;
/// Most columns accepted.
pub const MAX_COLUMNS: usize = 64;
/// Most numbers (rows × columns) accepted: 4 000 000 values are 32 MB in memory.
pub const MAX_CELLS: usize = 4_000_000;
/// Characters of an offending cell or name shown in an error message.
pub const SHOWN_CHARS: usize = 40;

/// The field delimiter of a CSV text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Delimiter {
    /// `,`
    Comma,
    /// `;`
    Semicolon,
    /// a tab character
    Tab,
}

const DELIMITERS: [Delimiter; 3] = [Delimiter::Comma, Delimiter::Semicolon, Delimiter::Tab];

impl Delimiter {
    /// The character.
    pub fn char(self) -> char {
        match self {
            Delimiter::Comma => ',',
            Delimiter::Semicolon => ';',
            Delimiter::Tab => '\t',
        }
    }

    /// The name in messages and on the command line (`comma`, `semicolon`, `tab`).
    pub fn name(self) -> &'static str {
        match self {
            Delimiter::Comma => "comma",
            Delimiter::Semicolon => "semicolon",
            Delimiter::Tab => "tab",
        }
    }

    /// Parses `comma`, `semicolon` or `tab` (or the characters themselves).
    ///
    /// # Errors
    /// [`Error::Invalid`] naming `field`.
    pub fn parse(text: &str, field: &str) -> Result<Delimiter> {
        match text {
            "comma" | "," => Ok(Delimiter::Comma),
            "semicolon" | ";" => Ok(Delimiter::Semicolon),
            "tab" | "\t" => Ok(Delimiter::Tab),
            other => Err(Error::invalid(field, format!("must be comma, semicolon or tab (got \"{}\")", shorten(other)))),
        }
    }

    /// Detects the delimiter from the header line and up to five data lines.
    ///
    /// The header is split (outside quotes) by each of `,` `;` and tab. One that does not occur
    /// is out; if exactly one occurs, it is the delimiter. If several occur, the one under which
    /// every sampled data line has as many cells as the header wins; if none or several qualify,
    /// the delimiter is ambiguous and an error says which characters competed. No delimiter at all
    /// means a single column.
    ///
    /// # Errors
    /// A message (without the file name) for an ambiguous header.
    fn detect(header: &str, sample: &[&str], header_line: usize) -> std::result::Result<(Delimiter, Option<String>), String> {
        let present: Vec<(Delimiter, usize)> = DELIMITERS.iter().map(|&d| (d, count_outside_quotes(header, d.char()))).filter(|&(_, c)| c > 0).collect();
        match present.as_slice() {
            [] => Ok((Delimiter::Comma, Some(format!("the header (line {header_line}) holds no comma, semicolon or tab: the file has a single column")))),
            [(d, _)] => Ok((*d, None)),
            several => {
                let fits = |d: Delimiter| {
                    let width = split_line(header, d.char()).map(|c| trimmed_width(&c)).unwrap_or(0);
                    !sample.is_empty() && sample.iter().all(|l| split_line(l, d.char()).map(|c| trimmed_width(&c) == width).unwrap_or(false))
                };
                let fitting: Vec<Delimiter> = several.iter().map(|&(d, _)| d).filter(|&d| fits(d)).collect();
                let described = several.iter().map(|(d, c)| format!("{c} {}{}", d.name(), if *c == 1 { "" } else { "s" })).collect::<Vec<_>>().join(" and ");
                match fitting.as_slice() {
                    [d] => Ok((
                        *d,
                        Some(format!(
                            "the header (line {header_line}) holds {described}; read as {}-separated because every row checked then has as many cells as the header",
                            d.name()
                        )),
                    )),
                    [] => Err(format!(
                        "line {header_line}: the delimiter is ambiguous: the header holds {described}, and with none of them do the first data rows have as many cells as the header; give the delimiter explicitly (comma, semicolon or tab)"
                    )),
                    _ => Err(format!(
                        "line {header_line}: the delimiter is ambiguous: the header holds {described}, and the first data rows split evenly with {}; give the delimiter explicitly",
                        fitting.iter().map(|d| d.name()).collect::<Vec<_>>().join(" and ")
                    )),
                }
            }
        }
    }
}

/// Options of [`Dataset::from_csv`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct CsvOptions {
    /// The delimiter, when it should not be detected.
    #[serde(default)]
    pub delimiter: Option<Delimiter>,
}

/// A table of named numeric columns (missing values are NaN).
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// File name, for messages.
    pub name: String,
    /// Column names, in file order, unique and non-empty.
    pub columns: Vec<String>,
    /// `values[c][r]`: column c, data row r; NaN for an empty cell.
    values: Vec<Vec<f64>>,
    /// The 1-based line of each data row in the text.
    lines: Vec<usize>,
    /// The delimiter (`None` for data that did not come from CSV).
    pub delimiter: Option<Delimiter>,
    /// Whether decimal commas were read.
    pub decimal_comma: bool,
    /// A sampling period found in a comment (`sampling period 0.1 s`), in s.
    pub comment_sampling_period: Option<f64>,
    /// Things worth knowing about the text that are not errors.
    pub warnings: Vec<String>,
}

/// `text` shortened to [`SHOWN_CHARS`] characters, with an ellipsis when cut.
pub fn shorten(text: &str) -> String {
    let mut chars = text.chars();
    let head: String = chars.by_ref().take(SHOWN_CHARS).collect();
    if chars.next().is_some() {
        format!("{head}…")
    } else {
        head
    }
}

/// Occurrences of `delim` outside double quotes.
fn count_outside_quotes(line: &str, delim: char) -> usize {
    let mut quoted = false;
    let mut n = 0;
    for c in line.chars() {
        if c == '"' {
            quoted = !quoted;
        } else if c == delim && !quoted {
            n += 1;
        }
    }
    n
}

/// Number of cells without the empty ones at the end.
fn trimmed_width(cells: &[Cell<'_>]) -> usize {
    cells.iter().rposition(|c| !c.text.trim().is_empty()).map(|p| p + 1).unwrap_or(0)
}

/// One field of a line: its text (quotes removed) and whether it was quoted.
#[derive(Debug, Clone)]
struct Cell<'a> {
    text: std::borrow::Cow<'a, str>,
}

/// Splits one line into fields (RFC 4180 quoting within the line). The error is the 1-based
/// field number and what is wrong.
fn split_line(line: &str, delim: char) -> std::result::Result<Vec<Cell<'_>>, (usize, String)> {
    let mut out = Vec::new();
    let mut rest = line;
    loop {
        let column = out.len() + 1;
        let lead = rest.len() - rest.trim_start_matches([' ']).len();
        let body = &rest[lead..];
        if let Some(inner) = body.strip_prefix('"') {
            // A quoted field: up to the closing quote, "" standing for one quote.
            let mut text = String::new();
            let mut chars = inner.char_indices().peekable();
            let mut end = None;
            while let Some((i, c)) = chars.next() {
                if c == '"' {
                    if matches!(chars.peek(), Some((_, '"'))) {
                        text.push('"');
                        chars.next();
                    } else {
                        end = Some(i + 1);
                        break;
                    }
                } else {
                    text.push(c);
                }
            }
            let Some(end) = end else {
                return Err((column, format!("a quote opens here but does not close on this line: \"{}", shorten(inner))));
            };
            let after = &inner[end..];
            let after_trim = after.trim_start_matches([' ']);
            out.push(Cell { text: std::borrow::Cow::Owned(text) });
            match after_trim.chars().next() {
                None => return Ok(out),
                Some(c) if c == delim => rest = &after_trim[c.len_utf8()..],
                Some(_) => return Err((column, format!("text after a closing quote: \"{}\"", shorten(after_trim)))),
            }
        } else {
            match rest.find(delim) {
                Some(p) => {
                    out.push(Cell { text: std::borrow::Cow::Borrowed(&rest[..p]) });
                    rest = &rest[p + delim.len_utf8()..];
                }
                None => {
                    out.push(Cell { text: std::borrow::Cow::Borrowed(rest) });
                    return Ok(out);
                }
            }
        }
    }
}

/// The lines of a text with their 1-based numbers (LF, CRLF or lone CR endings).
fn numbered_lines(text: &str) -> Vec<(usize, &str)> {
    let split: Vec<&str> = if text.contains('\n') { text.split('\n').collect() } else { text.split('\r').collect() };
    split.into_iter().enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l))).collect()
}

fn is_skipped(line: &str) -> bool {
    let t = line.trim();
    t.is_empty() || t.starts_with('#')
}

/// `sampling period <number> s` in a comment.
fn sampling_period_in(comment: &str) -> Option<f64> {
    let lower = comment.to_ascii_lowercase();
    let at = lower.find("sampling period")?;
    let rest = lower[at + "sampling period".len()..].trim_start().trim_start_matches(['=', ':']).trim_start();
    let number: String = rest.chars().take_while(|c| c.is_ascii_digit() || "+-.eE".contains(*c)).collect();
    let after = rest[number.len()..].trim_start();
    let h: f64 = number.parse().ok()?;
    (h.is_finite() && h > 0.0 && (after.starts_with('s') || after.is_empty())).then_some(h)
}

/// Reads one numeric cell: `Ok(None)` when empty.
fn number(text: &str, decimal_comma: bool) -> std::result::Result<Option<(f64, bool)>, String> {
    let t = text.trim();
    if t.is_empty() {
        return Ok(None);
    }
    let (v, used_comma) = match t.parse::<f64>() {
        Ok(v) => (v, false),
        Err(_) if decimal_comma && t.contains(',') && !t.contains('.') && t.matches(',').count() == 1 => {
            match t.replace(',', ".").parse::<f64>() {
                Ok(v) => (v, true),
                Err(_) => return Err(format!("\"{}\" is not a number", shorten(t))),
            }
        }
        Err(_) => {
            let hint = if t.split_whitespace().count() > 1 && t.split_whitespace().all(|w| w.parse::<f64>().is_ok()) {
                " (columns separated by spaces are not read: use a comma, semicolon or tab)"
            } else {
                ""
            };
            return Err(format!("\"{}\" is not a number{hint}", shorten(t)));
        }
    };
    if !v.is_finite() {
        return Err(format!("\"{}\" is not a finite number (NaN, infinities and overflowing values are refused)", shorten(t)));
    }
    Ok(Some((v, used_comma)))
}

impl Dataset {
    /// Parses CSV text (see the module doc) named `name` in messages.
    ///
    /// # Errors
    /// [`Error::Invalid`] named after the file, whose message begins with the line and column
    /// (1-based) and quotes the offending text: too large, no header, an empty or repeated
    /// header name, an ambiguous delimiter, a row with more or fewer cells than the header, a
    /// cell that is not a finite number, no data rows, too many rows, columns or values.
    pub fn from_csv(text: &str, name: &str, options: CsvOptions) -> Result<Dataset> {
        let file = shorten(if name.is_empty() { "data" } else { name });
        let fail = |message: String| Error::invalid(file.clone(), message);
        if text.len() > MAX_BYTES {
            return Err(fail(format!(
                "is too large: {} bytes, more than the limit of {} MiB (MAX_BYTES); use a shorter record",
                text.len(),
                MAX_BYTES / (1024 * 1024)
            )));
        }
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let lines = numbered_lines(text);
        let mut comment_sampling_period = None;
        let mut header_at = None;
        for (idx, (_, line)) in lines.iter().enumerate() {
            if is_skipped(line) {
                if comment_sampling_period.is_none() && line.trim_start().starts_with('#') {
                    comment_sampling_period = sampling_period_in(line);
                }
                continue;
            }
            header_at = Some(idx);
            break;
        }
        let Some(header_idx) = header_at else {
            return Err(fail(format!("line {}: there is no header row (the text is empty or holds only comments and blank lines)", lines.len().max(1))));
        };
        let (header_line, header_text) = lines[header_idx];
        let sample: Vec<&str> = lines[header_idx + 1..].iter().filter(|(_, l)| !is_skipped(l)).take(5).map(|(_, l)| *l).collect();
        let mut warnings = Vec::new();
        let delimiter = match options.delimiter {
            Some(d) => d,
            None => {
                let (d, note) = Delimiter::detect(header_text, &sample, header_line).map_err(fail)?;
                warnings.extend(note);
                d
            }
        };
        let delim = delimiter.char();
        let header = split_line(header_text, delim).map_err(|(c, m)| fail(format!("line {header_line}, column {c}: {m}")))?;
        let width = trimmed_width(&header);
        if width > MAX_COLUMNS {
            return Err(fail(format!("line {header_line}: the header has {width} columns, more than the limit of {MAX_COLUMNS} (MAX_COLUMNS)")));
        }
        let mut columns: Vec<String> = Vec::with_capacity(width);
        for (i, cell) in header.iter().take(width).enumerate() {
            let name = cell.text.trim().to_string();
            if name.is_empty() {
                return Err(fail(format!("line {header_line}, column {}: the header name is empty (every column needs a name)", i + 1)));
            }
            if let Some(j) = columns.iter().position(|c| *c == name) {
                return Err(fail(format!("line {header_line}, column {}: the header name \"{}\" repeats column {}", i + 1, shorten(&name), j + 1)));
            }
            columns.push(name);
        }
        if !columns.is_empty() && columns.iter().all(|c| c.parse::<f64>().is_ok()) {
            return Err(fail(format!(
                "line {header_line}: the first row must be a header of column names, but it holds numbers (\"{}\")",
                shorten(header_text.trim())
            )));
        }
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); width];
        let mut rows_lines = Vec::new();
        let mut decimal_comma = false;
        let comma_decimals = delimiter != Delimiter::Comma;
        for &(line_no, line) in &lines[header_idx + 1..] {
            if is_skipped(line) {
                continue;
            }
            if rows_lines.len() >= MAX_ROWS {
                return Err(fail(format!("line {line_no}: more than {MAX_ROWS} data rows, the limit (MAX_ROWS); use a shorter record")));
            }
            if (rows_lines.len() + 1) * width > MAX_CELLS {
                return Err(fail(format!(
                    "line {line_no}: more than {MAX_CELLS} values ({} rows of {width} columns), the limit (MAX_CELLS); use fewer rows or columns",
                    rows_lines.len() + 1
                )));
            }
            let cells = split_line(line, delim).map_err(|(c, m)| fail(format!("line {line_no}, column {c}: {m}")))?;
            let used = trimmed_width(&cells);
            if used > width {
                let extra = &cells[width];
                return Err(fail(format!(
                    "line {line_no}, column {}: the row has {used} cells but the header (line {header_line}) has {width} columns (extra cell \"{}\")",
                    width + 1,
                    shorten(extra.text.trim())
                )));
            }
            if cells.len() < width {
                return Err(fail(format!(
                    "line {line_no}, column {}: the row has {} cells but the header (line {header_line}) has {width} columns (\"{}\"); leave a cell empty with two delimiters in a row",
                    cells.len() + 1,
                    cells.len(),
                    shorten(line.trim())
                )));
            }
            for (c, cell) in cells.iter().take(width).enumerate() {
                let v = number(&cell.text, comma_decimals)
                    .map_err(|m| fail(format!("line {line_no}, column {} ({}): {m}", c + 1, shorten(&columns[c]))))?;
                values[c].push(match v {
                    Some((x, comma)) => {
                        decimal_comma |= comma;
                        x
                    }
                    None => f64::NAN,
                });
            }
            rows_lines.push(line_no);
        }
        if rows_lines.is_empty() {
            return Err(fail(format!("line {header_line}: there are no data rows after the header")));
        }
        if decimal_comma {
            warnings.push(format!("decimal commas were read as decimal points (the delimiter is a {})", delimiter.name()));
        }
        Ok(Dataset { name: file, columns, values, lines: rows_lines, delimiter: Some(delimiter), decimal_comma, comment_sampling_period, warnings })
    }

    /// A data set from columns already in memory (`values[c]` is column `c`, all of one length;
    /// NaN marks a missing value); row `r` is reported as line `r + 1`.
    ///
    /// # Errors
    /// [`Error::Invalid`] for empty, repeated or too many names, columns of different lengths,
    /// too many rows, or no rows.
    pub fn from_columns(name: &str, columns: Vec<String>, values: Vec<Vec<f64>>) -> Result<Dataset> {
        let file = shorten(if name.is_empty() { "data" } else { name });
        if columns.len() != values.len() || columns.is_empty() || columns.len() > MAX_COLUMNS {
            return Err(Error::invalid(file, format!("must have between 1 and {MAX_COLUMNS} named columns (got {} names for {} columns)", columns.len(), values.len())));
        }
        let rows = values[0].len();
        if rows == 0 || rows > MAX_ROWS || values.iter().any(|v| v.len() != rows) {
            return Err(Error::invalid(file, format!("columns must all have between 1 and {MAX_ROWS} rows, the same number")));
        }
        for (i, c) in columns.iter().enumerate() {
            if c.is_empty() || columns[..i].contains(c) {
                return Err(Error::invalid(file, format!("column {} has an empty or repeated name \"{}\"", i + 1, shorten(c))));
            }
        }
        Ok(Dataset { name: file, columns, values, lines: (1..=rows).collect(), delimiter: None, decimal_comma: false, comment_sampling_period: None, warnings: Vec::new() })
    }

    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.lines.len()
    }

    /// The index of the column called `name`.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// Column `index` (NaN for missing values); empty when out of range.
    pub fn column(&self, index: usize) -> &[f64] {
        self.values.get(index).map(Vec::as_slice).unwrap_or(&[])
    }

    /// The 1-based text line of data row `row` (0 when out of range).
    pub fn line_of(&self, row: usize) -> usize {
        self.lines.get(row).copied().unwrap_or(0)
    }

    /// Values `from .. from + count` of column `index`, refusing a missing one with its line and
    /// column.
    ///
    /// # Errors
    /// [`Error::Invalid`] named after the file for a missing value or a range past the end.
    pub fn values(&self, index: usize, from: usize, count: usize, why: &str) -> Result<&[f64]> {
        let col = self.column(index);
        let end = from.checked_add(count).filter(|&e| e <= col.len()).ok_or_else(|| Error::invalid(&self.name, format!("has {} rows; rows {from} … {from}+{count} do not exist", col.len())))?;
        let slice = &col[from..end];
        if let Some(k) = slice.iter().position(|v| v.is_nan()) {
            let row = from + k;
            return Err(Error::invalid(
                &self.name,
                format!("line {}, column {} ({}): the cell is empty, but {why} uses it", self.line_of(row), index + 1, shorten(&self.columns[index])),
            ));
        }
        Ok(slice)
    }

    /// Number of missing values of column `index`.
    pub fn missing(&self, index: usize) -> usize {
        self.column(index).iter().filter(|v| v.is_nan()).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn parse(text: &str) -> Result<Dataset> {
        Dataset::from_csv(text, "t.csv", CsvOptions::default())
    }

    #[test]
    fn quoted_fields_keep_delimiters_and_doubled_quotes() {
        let cells = split_line(r#""a,b", "say ""hi""",c"#, ',').unwrap();
        let texts: Vec<&str> = cells.iter().map(|c| c.text.as_ref()).collect();
        assert_eq!(texts, ["a,b", "say \"hi\"", "c"]);
        assert!(split_line(r#""open,1"#, ',').unwrap_err().1.contains("does not close"));
        assert_eq!(split_line(r#""x" y,1"#, ',').unwrap_err().0, 1);
    }

    #[test]
    fn a_sampling_period_in_a_comment_is_read() {
        assert_eq!(sampling_period_in("# ddpp 0.1.0 experiment record: sampling period 0.1 s; angles in rad"), Some(0.1));
        assert_eq!(sampling_period_in("# sampling period: 2.5e-3 s"), Some(2.5e-3));
        assert_eq!(sampling_period_in("# sampling period unknown"), None);
    }

    #[test]
    fn lone_carriage_returns_and_a_byte_order_mark_are_handled() {
        let d = parse("\u{feff}a,b\r1,2\r3,4\r").unwrap();
        assert_eq!(d.columns, ["a", "b"]);
        assert_eq!(d.rows(), 2);
        assert_eq!(d.line_of(1), 3);
    }

    #[test]
    fn decimal_commas_are_read_only_with_another_delimiter() {
        let d = parse("a;b\n1,5;2\n").unwrap();
        assert!(d.decimal_comma && (d.column(0)[0] - 1.5).abs() < 1e-15);
        assert!(d.warnings.iter().any(|w| w.contains("decimal commas")));
    }
}
