//! Byte-level helpers shared by the text readers (TRC, `.mot`, IMU text): line splitting
//! with 1-based numbers, field splitting, and number parsing from slices without
//! allocating, each failure turned into an [`Error`] that names line and column.

use crate::{Error, Format, Location, Result};

/// Lines of a byte buffer, `\n` or `\r\n` terminated, with their 1-based numbers. A
/// UTF-8 byte-order mark at the start is skipped.
#[derive(Debug, Clone)]
pub(crate) struct Lines<'a> {
    rest: &'a [u8],
    number: usize,
}

impl<'a> Lines<'a> {
    /// Lines of `bytes`.
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        let rest = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        Self { rest, number: 0 }
    }

    /// Number of the line returned last (0 before the first).
    pub(crate) fn number(&self) -> usize {
        self.number
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a [u8]);

    fn next(&mut self) -> Option<Self::Item> {
        if self.rest.is_empty() {
            return None;
        }
        let (line, rest) = match self.rest.iter().position(|&b| b == b'\n') {
            Some(i) => (&self.rest[..i], &self.rest[i + 1..]),
            None => (self.rest, &self.rest[self.rest.len()..]),
        };
        self.rest = rest;
        self.number += 1;
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        Some((self.number, line))
    }
}

/// `bytes` without leading and trailing ASCII whitespace and NUL bytes.
pub(crate) fn trim(bytes: &[u8]) -> &[u8] {
    let pad = |b: &u8| b.is_ascii_whitespace() || *b == 0;
    let start = bytes.iter().position(|b| !pad(b)).unwrap_or(bytes.len());
    let end = bytes.iter().rposition(|b| !pad(b)).map_or(start, |i| i + 1);
    &bytes[start..end]
}

/// `bytes` trimmed and without one pair of surrounding double quotes.
pub(crate) fn unquote(bytes: &[u8]) -> &[u8] {
    let t = trim(bytes);
    if t.len() >= 2 && t[0] == b'"' && t[t.len() - 1] == b'"' {
        &t[1..t.len() - 1]
    } else {
        t
    }
}

/// True when the line holds nothing but whitespace, NULs and `delimiter`s.
pub(crate) fn is_blank(line: &[u8], delimiter: u8) -> bool {
    line.iter()
        .all(|&b| b == delimiter || b.is_ascii_whitespace() || b == 0)
}

/// Splits `line` into `out` at `delimiter` (cleared first). With `b' '` as the delimiter,
/// runs of spaces and tabs separate fields and leading/trailing blanks give no fields.
pub(crate) fn split<'a>(line: &'a [u8], delimiter: u8, out: &mut Vec<&'a [u8]>) {
    out.clear();
    if delimiter == b' ' {
        out.extend(
            line.split(|&b| b == b' ' || b == b'\t')
                .filter(|f| !f.is_empty()),
        );
    } else {
        out.extend(line.split(|&b| b == delimiter));
    }
}

/// Drops trailing fields that are empty after trimming.
pub(crate) fn drop_trailing_empty(fields: &mut Vec<&[u8]>) {
    while fields.last().is_some_and(|f| trim(f).is_empty()) {
        fields.pop();
    }
}

/// Text of a slice for messages and labels (lossy UTF-8, trimmed, at most 60 chars).
pub(crate) fn shown(bytes: &[u8]) -> String {
    let s = String::from_utf8_lossy(trim(bytes));
    if s.chars().count() > 60 {
        let mut t: String = s.chars().take(57).collect();
        t.push_str("...");
        t
    } else {
        s.into_owned()
    }
}

/// Text of a slice as a label or header value: lossy UTF-8, trimmed of blanks and NULs.
pub(crate) fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(trim(bytes)).into_owned()
}

/// Where: `line`, 1-based `column` (field).
pub(crate) fn at(line: usize, column: usize) -> Location {
    Location::Line {
        line,
        column: Some(column),
    }
}

/// A number from a field; `None` when the field is empty (after trimming and quotes).
pub(crate) fn parse_opt_f64(
    format: Format,
    field: &[u8],
    line: usize,
    column: usize,
) -> Result<Option<f64>> {
    let t = unquote(field);
    if t.is_empty() {
        return Ok(None);
    }
    std::str::from_utf8(t)
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .map(Some)
        .ok_or_else(|| Error::BadNumber {
            format,
            at: at(line, column),
            text: shown(field),
            expected: "a number",
        })
}

/// A number from a field; empty fields are an error.
pub(crate) fn parse_f64(format: Format, field: &[u8], line: usize, column: usize) -> Result<f64> {
    parse_opt_f64(format, field, line, column)?.ok_or_else(|| Error::BadNumber {
        format,
        at: at(line, column),
        text: String::new(),
        expected: "a number (the cell is empty)",
    })
}

/// A finite, positive number (a rate).
pub(crate) fn parse_rate(format: Format, field: &[u8], line: usize, column: usize) -> Result<f64> {
    let v = parse_f64(format, field, line, column)?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::BadNumber {
            format,
            at: at(line, column),
            text: shown(field),
            expected: "a positive rate in Hz",
        })
    }
}

/// A whole number ≥ 0; `1.0`-style integral floats are accepted (some exporters write
/// counters as floats).
pub(crate) fn parse_count(format: Format, field: &[u8], line: usize, column: usize) -> Result<u64> {
    let t = unquote(field);
    let bad = || Error::BadNumber {
        format,
        at: at(line, column),
        text: shown(field),
        expected: "a whole number ≥ 0",
    };
    let s = std::str::from_utf8(t).map_err(|_| bad())?;
    if let Ok(v) = s.parse::<u64>() {
        return Ok(v);
    }
    let v = s.parse::<f64>().map_err(|_| bad())?;
    // 2^53: beyond it a float no longer names one integer.
    if v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v <= 9_007_199_254_740_992.0 {
        Ok(v as u64)
    } else {
        Err(bad())
    }
}

/// A signed whole number (a frame number); integral floats accepted.
pub(crate) fn parse_int(format: Format, field: &[u8], line: usize, column: usize) -> Result<i64> {
    let t = unquote(field);
    let bad = || Error::BadNumber {
        format,
        at: at(line, column),
        text: shown(field),
        expected: "a whole number",
    };
    let s = std::str::from_utf8(t).map_err(|_| bad())?;
    if let Ok(v) = s.parse::<i64>() {
        return Ok(v);
    }
    let v = s.parse::<f64>().map_err(|_| bad())?;
    if v.is_finite() && v.fract() == 0.0 && v.abs() <= 9_007_199_254_740_992.0 {
        Ok(v as i64)
    } else {
        Err(bad())
    }
}

/// The delimiter a header line most likely uses: tab, comma or semicolon, whichever is
/// most frequent; `b' '` (runs of blanks) when none occurs.
pub(crate) fn guess_delimiter(line: &[u8]) -> u8 {
    let count = |d: u8| line.iter().filter(|&&b| b == d).count();
    let (tab, comma, semi) = (count(b'\t'), count(b','), count(b';'));
    if tab == 0 && comma == 0 && semi == 0 {
        b' '
    } else if tab >= comma && tab >= semi {
        b'\t'
    } else if comma >= semi {
        b','
    } else {
        b';'
    }
}

/// A `u64` count as `usize`, saturating (only matters on 32-bit targets).
pub(crate) fn to_usize(v: u64) -> usize {
    usize::try_from(v).unwrap_or(usize::MAX)
}

/// A syntax error at a line.
pub(crate) fn syntax(format: Format, at: Location, message: impl Into<String>) -> Error {
    Error::Syntax {
        format,
        at,
        message: message.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_number_from_one_and_strip_cr() {
        let l: Vec<_> = Lines::new(b"\xEF\xBB\xBFa\r\nb\n\nc").collect();
        assert_eq!(
            l,
            vec![
                (1, &b"a"[..]),
                (2, &b"b"[..]),
                (3, &b""[..]),
                (4, &b"c"[..])
            ]
        );
    }

    #[test]
    fn counts_accept_integral_floats_only() {
        let f = Format::XsensAwinda;
        assert_eq!(parse_count(f, b" 12.0 ", 1, 1), Ok(12));
        assert_eq!(parse_count(f, b"00472", 1, 1), Ok(472));
        assert!(parse_count(f, b"1.5", 1, 1).is_err());
        assert!(parse_count(f, b"-1", 1, 1).is_err());
        assert!(parse_count(f, b"nan", 1, 1).is_err());
    }

    #[test]
    fn trimming_removes_nul_padding() {
        assert_eq!(trim(b"\0\0 ab \0\r"), b"ab");
        assert_eq!(trim(b"\0\0"), b"");
    }
}
