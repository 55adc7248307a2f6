//! CSV output of time series and generic numeric tables, plus a reader.
//!
//! Format (RFC 4180 quoting, `\n` line ends, `,` separator):
//!
//! ```text
//! t [s],z_body [m],"F_wheel,1 [N]"
//! 0,0,8.5e4
//! 0.001,-1.25e-6,85012.5
//! ```
//!
//! * The header of a series file is `t [s]` followed by `name [unit]` for
//!   each column; a column with an empty unit is written `name [-]`
//!   (dimensionless). Fields are quoted only where CSV requires it.
//! * Numbers use Rust's shortest round-trip representation of `f64`
//!   (the output of `Display`/`LowerExp` without precision is the shortest
//!   digit string that parses back to the identical bits), so a file read back
//!   with [`read_series_csv`] reproduces every value bit for bit. Plain
//!   notation is used for magnitudes in [1e-5, 1e16) and scientific notation
//!   otherwise, to keep very small/large values short.
//! * Non-finite values are rejected ([`IoError::NonFinite`]): a NaN in a
//!   result file almost always hides an upstream failure.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{self, BufReader};
use std::path::Path;

use crate::atomic::write_atomic;
use crate::IoError;

/// One named data column of a time series.
#[derive(Debug, Clone, Copy)]
pub struct Column<'a> {
    /// Quantity name, e.g. `"z_body"`. Any text; quoted in the CSV if needed.
    pub name: &'a str,
    /// SI unit of the values, e.g. `"m"`, `"m/s^2"`, `"N"`; `""` means
    /// dimensionless and is written as `-`.
    pub unit: &'a str,
    /// Samples, one per time instant, in `unit`.
    pub values: &'a [f64],
}

/// Header text `name [unit]` used for a column (`name [-]` if `unit` is empty).
pub fn header_for(name: &str, unit: &str) -> String {
    let unit = if unit.is_empty() { "-" } else { unit };
    format!("{name} [{unit}]")
}

/// Splits a header of the form `name [unit]` into `(name, Some(unit))`;
/// a header without a trailing bracketed unit gives `(header, None)`.
pub fn split_header(header: &str) -> (&str, Option<&str>) {
    let h = header.trim_end();
    if let Some(body) = h.strip_suffix(']') {
        if let Some(open) = body.rfind(" [") {
            return (&body[..open], Some(&body[open + 2..]));
        }
    }
    (header, None)
}

/// Writes a time-series CSV: header `t [s],name [unit],...`, then one row per
/// entry of `time`.
///
/// `time` is in seconds; each column's values are in its `unit`.
///
/// # Errors
/// [`IoError::LengthMismatch`] naming the first column whose length differs
/// from `time.len()`; [`IoError::NonFinite`] for NaN/inf in `time` (reported
/// as `"t"`) or a column; I/O errors as in [`write_atomic`]. Validation happens
/// before any file is created.
pub fn write_series_csv(path: &Path, time: &[f64], columns: &[Column<'_>]) -> Result<(), IoError> {
    check_finite("t", time)?;
    for c in columns {
        if c.values.len() != time.len() {
            return Err(IoError::LengthMismatch {
                column: c.name.to_owned(),
                expected: time.len(),
                got: c.values.len(),
            });
        }
        check_finite(c.name, c.values)?;
    }
    write_atomic(path, |w| {
        {
            // the header through the CSV writer (names may need quoting)
            let mut csv = csv::WriterBuilder::new().from_writer(&mut *w);
            csv.write_field(header_for("t", "s"))?;
            for c in columns {
                csv.write_field(header_for(c.name, c.unit))?;
            }
            csv.write_record(None::<&[u8]>)?;
            csv.flush()?;
        }
        // numbers never need quoting: one row at a time into one reused
        // buffer, no allocation per value
        let mut buf = String::with_capacity(32);
        let mut line = Vec::with_capacity(24 * (columns.len() + 1));
        for (i, &t) in time.iter().enumerate() {
            line.clear();
            format_f64(&mut buf, t);
            line.extend_from_slice(buf.as_bytes());
            for c in columns {
                format_f64(&mut buf, c.values[i]);
                line.push(b',');
                line.extend_from_slice(buf.as_bytes());
            }
            line.push(b'\n');
            w.write_all(&line)?;
        }
        Ok(())
    })
}

/// Writes a generic numeric table (e.g. FRF samples or a table of modes):
/// one header line from `headers` (written verbatim, quoted if needed; put
/// units in them, e.g. `"f [Hz]"`) and one CSV row per entry of `rows`.
///
/// # Errors
/// [`IoError::Empty`] if `headers` is empty; [`IoError::RowLength`] for the
/// first row whose length differs from `headers.len()`;
/// [`IoError::NonFinite`] (with `what = "table row R"` and the column index)
/// for NaN/inf; I/O errors as in [`write_atomic`].
pub fn write_table_csv<S, R>(path: &Path, headers: &[S], rows: &[R]) -> Result<(), IoError>
where
    S: AsRef<str>,
    R: AsRef<[f64]>,
{
    if headers.is_empty() {
        return Err(IoError::Empty {
            what: "table header".into(),
        });
    }
    for (r, row) in rows.iter().enumerate() {
        let row = row.as_ref();
        if row.len() != headers.len() {
            return Err(IoError::RowLength {
                row: r,
                expected: headers.len(),
                got: row.len(),
            });
        }
        if let Some(i) = row.iter().position(|v| !v.is_finite()) {
            return Err(IoError::NonFinite {
                what: format!("table row {r}"),
                index: i,
                value: row[i],
            });
        }
    }
    write_atomic(path, |w| {
        let mut csv = csv::WriterBuilder::new().from_writer(w);
        csv.write_record(headers.iter().map(|h| h.as_ref()))?;
        let mut buf = String::with_capacity(32);
        for row in rows {
            for &v in row.as_ref() {
                write_number(&mut csv, &mut buf, v)?;
            }
            csv.write_record(None::<&[u8]>)?;
        }
        csv.flush()
    })
}

/// Reads a CSV written by [`write_series_csv`] or [`write_table_csv`] (or any
/// rectangular numeric CSV with one header line).
///
/// Returns the header strings verbatim (use [`split_header`] to separate
/// names and units) and the data column by column; for a series file the
/// first column is time in seconds.
///
/// # Errors
/// [`IoError::Io`] if the file cannot be read; [`IoError::Csv`] with the line
/// number for malformed CSV, rows of unequal length, text that is not a
/// number, or non-finite numbers.
pub fn read_series_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), IoError> {
    let file = File::open(path).map_err(|e| IoError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(BufReader::new(file));
    let headers: Vec<String> = rdr
        .headers()
        .map_err(|e| csv_err(path, e))?
        .iter()
        .map(str::to_owned)
        .collect();
    let mut columns = vec![Vec::new(); headers.len()];
    let mut record = csv::StringRecord::new();
    while rdr.read_record(&mut record).map_err(|e| csv_err(path, e))? {
        let line = record.position().map_or(0, |p| p.line());
        for (j, field) in record.iter().enumerate() {
            let v: f64 = field.parse().map_err(|_| IoError::Csv {
                path: path.to_path_buf(),
                line,
                message: format!("column '{}': '{field}' is not a number", headers[j]),
            })?;
            if !v.is_finite() {
                return Err(IoError::Csv {
                    path: path.to_path_buf(),
                    line,
                    message: format!("column '{}': non-finite value '{field}'", headers[j]),
                });
            }
            columns[j].push(v);
        }
    }
    Ok((headers, columns))
}

fn check_finite(what: &str, values: &[f64]) -> Result<(), IoError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(IoError::NonFinite {
            what: format!("column '{what}'"),
            index: i,
            value: values[i],
        }),
        None => Ok(()),
    }
}

fn csv_err(path: &Path, e: csv::Error) -> IoError {
    let line = e.position().map_or(0, |p| p.line());
    let message = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(source) => IoError::Io {
            path: path.to_path_buf(),
            source,
        },
        _ => IoError::Csv {
            path: path.to_path_buf(),
            line,
            message,
        },
    }
}

/// True when the exact decimal expansion of `v` ends within 18
/// significant digits (or `|v| ≥ 1e17`): only then can two shortest digit
/// strings be equally close to `v`, a tie that Ryū breaks to even and
/// `core::fmt` does not. `v = m·2^e` with odd `m` has the expansion
/// `m·5^(−e)` for `e < 0`, and is an integer for `e ≥ 0`.
fn may_tie(v: f64) -> bool {
    let bits = v.abs().to_bits();
    let (exp, frac) = ((bits >> 52) & 0x7ff, bits & ((1u64 << 52) - 1));
    let (mut m, mut e) = if exp == 0 {
        (frac, -1074i64)
    } else {
        (frac | (1u64 << 52), exp as i64 - 1075)
    };
    if m == 0 {
        return false;
    }
    let tz = m.trailing_zeros();
    m >>= tz;
    e += i64::from(tz);
    if e >= 0 {
        return v.abs() >= 1e17;
    }
    let j = (-e) as u32;
    // 5^27 > 10^18: a longer expansion cannot end within 18 digits
    j <= 26 && u128::from(m) * 5u128.pow(j) < 10u128.pow(18)
}

/// Shortest round-trip text for a finite `v` (see module docs).
///
/// The digits come from Ryū (Adams, PLDI 2018: the shortest digit string
/// that reads back to the same bits, the closest one if several), laid out
/// exactly as Rust's `Display` (plain) and `LowerExp` (scientific) lay out
/// their own shortest digits, so files are byte-identical to those
/// formats.
pub(crate) fn format_f64(buf: &mut String, v: f64) {
    buf.clear();
    // a possible tie keeps `core::fmt` (see `may_tie`)
    if may_tie(v) {
        let a = v.abs();
        if a == 0.0 || (1e-5..1e16).contains(&a) {
            let _ = write!(buf, "{v}");
        } else {
            let _ = write!(buf, "{v:e}");
        }
        return;
    }
    let mut r = ryu::Buffer::new();
    let text = r.format_finite(v);
    let (neg, text) = match text.strip_prefix('-') {
        Some(t) => (true, t),
        None => (false, text),
    };
    // split Ryū's text into its significant digits and the decimal exponent
    // of the first one: value = 0.d1d2… × 10^(point)
    let (mant, exp) = match text.find('e') {
        Some(i) => (&text[..i], text[i + 1..].parse::<i32>().unwrap_or(0)),
        None => (text, 0),
    };
    let mut digits = [0u8; 24];
    let mut nd = 0usize;
    let mut point = exp;
    let mut seen_point = false;
    let mut leading = true;
    for &b in mant.as_bytes() {
        if b == b'.' {
            seen_point = true;
            continue;
        }
        if leading && b == b'0' {
            // a leading zero before the point is no digit; after it, it
            // shifts the first significant digit right
            if seen_point {
                point -= 1;
            }
            continue;
        }
        leading = false;
        if !seen_point {
            point += 1;
        }
        if nd < digits.len() {
            digits[nd] = b;
            nd += 1;
        }
    }
    while nd > 1 && digits[nd - 1] == b'0' {
        nd -= 1;
    }
    if neg {
        buf.push('-');
    }
    let digits = &digits[..nd];
    let a = v.abs();
    if nd == 0 || a == 0.0 {
        buf.push('0');
        return;
    }
    if (1e-5..1e16).contains(&a) {
        // plain: as `{}`
        let nd = digits.len() as i32;
        if point <= 0 {
            buf.push_str("0.");
            for _ in 0..-point {
                buf.push('0');
            }
            push_digits(buf, digits);
        } else if point >= nd {
            push_digits(buf, digits);
            for _ in 0..point - nd {
                buf.push('0');
            }
        } else {
            let (int, frac) = digits.split_at(point as usize);
            push_digits(buf, int);
            buf.push('.');
            push_digits(buf, frac);
        }
    } else {
        // scientific: as `{:e}`, d.ddd e±x
        push_digits(buf, &digits[..1]);
        if digits.len() > 1 {
            buf.push('.');
            push_digits(buf, &digits[1..]);
        }
        buf.push('e');
        let _ = write!(buf, "{}", point - 1);
    }
}

fn push_digits(buf: &mut String, d: &[u8]) {
    for &b in d {
        buf.push(b as char);
    }
}

fn write_number<W: io::Write>(
    csv: &mut csv::Writer<W>,
    buf: &mut String,
    v: f64,
) -> Result<(), csv::Error> {
    format_f64(buf, v);
    csv.write_field(buf.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The layout of `core::fmt` that `format_f64` reproduces.
    fn std_layout(v: f64) -> String {
        let a = v.abs();
        if a == 0.0 || (1e-5..1e16).contains(&a) {
            format!("{v}")
        } else {
            format!("{v:e}")
        }
    }

    #[test]
    fn number_format_matches_core_fmt() {
        let mut buf = String::new();
        let mut check = |v: f64| {
            if v.is_finite() {
                format_f64(&mut buf, v);
                assert_eq!(buf, std_layout(v), "bits {:#x}", v.to_bits());
            }
        };
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            100.0,
            1e15,
            1e16,
            1e-5,
            9.99999e-6,
            123456.0,
            0.001,
            1.5e-7,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            1.0 / 3.0,
            2.0f64.sqrt(),
        ] {
            check(v);
            check(-v);
        }
        // ties: short binary fractions at every scale, large and small
        for k in 0..200_000u64 {
            check(1.9811e15 + 0.125 * k as f64);
            check(2.4727794678795e13 + 0.0625 * k as f64);
            check(f64::from_bits(0x42f0_0000_0000_0000 + k * 7_919_813));
            check((k as f64 + 0.5) * 2f64.powi(-((k % 60) as i32)));
            check((2 * k + 1) as f64 * 2f64.powi((k % 80) as i32));
        }
        // every binade, with SplitMix64 mantissas
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        for i in 0..400_000u64 {
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            check(f64::from_bits(z));
            // values of a physical size: short decimals and their neighbours
            let e = (i % 40) as i32 - 20;
            let d = ((z >> 11) % 100_000) as f64 * 10f64.powi(e);
            check(d);
            check(f64::from_bits(d.to_bits().wrapping_add(1)));
        }
    }

    #[test]
    fn number_format_round_trips_extremes() {
        let mut buf = String::new();
        for v in [
            0.0,
            -0.0,
            1.0,
            0.1,
            1.0 / 3.0,
            -2.5e-300,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            -f64::MAX,
            1e16,
            9.999999999999998e15,
            1e-5,
            9.99999e-6,
        ] {
            format_f64(&mut buf, v);
            let back: f64 = buf.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} -> {buf}");
            // Plain notation never degenerates into hundreds of digits.
            assert!(buf.len() <= 24, "{buf}");
        }
    }

    #[test]
    fn header_split() {
        assert_eq!(split_header("z [m/s^2]"), ("z", Some("m/s^2")));
        assert_eq!(split_header("a [b] [N]"), ("a [b]", Some("N")));
        assert_eq!(split_header("plain"), ("plain", None));
        assert_eq!(header_for("k", ""), "k [-]");
    }
}
