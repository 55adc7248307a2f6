//! Reading a measured profile from a CSV file.
//!
//! Format: comma-separated, first column `x` \[m\], second column `z` \[m\]; further
//! columns are ignored. Lines starting with `#` and blank lines are skipped; cells may
//! be padded with spaces. The first remaining row is taken as a header (and skipped)
//! if neither of its first two cells is a number. At least two data rows with strictly
//! increasing `x` are required. Every error names the file and the 1-based line.
//!
//! Units: a header cell may name its unit in square brackets or parentheses
//! (`x [m]`, `z (mm)`) or as a word after `_` (`z_mm`, `z_mm_left`); `m`, `mm`, `cm`,
//! `km`, `um`/`µm` are converted to metres, any other unit is refused (never
//! read as metres silently). Without a header, or without a unit in it, the
//! columns are metres.
//!
//! Size: a file is read up to [`MAX_CSV_BYTES`] and [`MAX_CSV_ROWS`] data
//! rows; beyond either (a file that never ends, such as `/dev/zero`) it is
//! refused before memory runs out.

use super::{CubicSpline, SplineEnd};
use crate::errors::{ProfileError, Result};
use std::path::Path;

/// Reads `(x, z)` columns \[m\] from `path` (format in the module docs) and interpolates
/// them with a [`SplineEnd::Natural`] cubic spline. Natural ends are chosen because
/// their zero end curvature matches the held (flat) extension outside the data.
pub fn read_csv_profile(path: &Path) -> Result<CubicSpline> {
    read_csv_profile_with(path, SplineEnd::Natural)
}

/// As [`read_csv_profile`] with a chosen spline end condition.
pub fn read_csv_profile_with(path: &Path, end: SplineEnd) -> Result<CubicSpline> {
    let (xs, zs) = read_csv_points(path)?;
    CubicSpline::new(xs, zs, end)
}

/// Reads and validates the `(x, z)` columns \[m\] of a profile CSV file without
/// interpolating them. Returns `(xs, zs)`.
pub fn read_csv_points(path: &Path) -> Result<(Vec<f64>, Vec<f64>)> {
    let file = path.to_path_buf();
    let too_large = || too_large(path);
    let handle = open_bounded(path)?;
    // Devices and pipes report no length: count what is read instead.
    let limited = Limited {
        inner: handle,
        remaining: MAX_CSV_BYTES,
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(limited);

    let mut xs = Vec::new();
    let mut zs = Vec::new();
    let mut first_row = true;
    let mut scale = [1.0, 1.0];
    let mut record = csv::StringRecord::new();
    loop {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                if reader.get_ref().remaining == 0 {
                    return Err(too_large());
                }
                return Err(csv_error(&file, e));
            }
        }
        if reader.get_ref().remaining == 0 || xs.len() >= MAX_CSV_ROWS {
            return Err(too_large());
        }
        let line = record.position().map_or(0, |p| p.line());
        let cells: [Option<&str>; 2] = [record.get(0), record.get(1)];
        let is_header = first_row
            && cells
                .iter()
                .all(|c| c.is_none_or(|s| s.parse::<f64>().is_err()));
        first_row = false;
        if is_header {
            for (k, c) in cells.iter().enumerate() {
                if let Some(c) = c {
                    scale[k] = header_unit(&file, line, k + 1, c)?;
                }
            }
            continue;
        }
        let (Some(cx), Some(cz)) = (cells[0], cells[1]) else {
            return Err(ProfileError::CsvMissingColumn {
                file,
                line,
                found: record.len(),
            });
        };
        let x = parse_cell(&file, line, 1, cx)? * scale[0];
        let z = parse_cell(&file, line, 2, cz)? * scale[1];
        if let Some(&previous_m) = xs.last() {
            if x <= previous_m {
                return Err(ProfileError::CsvNotIncreasing {
                    file,
                    line,
                    previous_m,
                    x_m: x,
                });
            }
        }
        xs.push(x);
        zs.push(z);
    }
    if xs.len() < 2 {
        return Err(ProfileError::CsvTooFewRows {
            file,
            rows: xs.len(),
        });
    }
    Ok((xs, zs))
}

/// Reads an elevation record at a constant station spacing — the form
/// runway and road profilers write and FAA's ProFAA reads: one record a
/// line, the elevation in column `column` (1-based) of cells separated by
/// commas, semicolons, tabs or spaces; `#` lines, blank lines and leading
/// lines whose column is not a number (a header) are skipped. Record `k`
/// stands at `x = start_m + k·spacing_m`; elevations are multiplied by
/// `metres_per_unit` (0.3048 for feet). Bounded like [`read_csv_points`];
/// every error names the file and the line. Returns `(xs, zs)` in metres.
pub fn read_elevations(
    path: &Path,
    spacing_m: f64,
    start_m: f64,
    metres_per_unit: f64,
    column: usize,
) -> Result<(Vec<f64>, Vec<f64>)> {
    use std::io::{BufRead, Read};
    let file = path.to_path_buf();
    let too_large = || too_large(path);
    let handle = open_bounded(path)?;
    // one byte more than allowed: reaching it means the file is too large
    let reader = std::io::BufReader::new(handle.take(MAX_CSV_BYTES + 1));
    let mut zs = Vec::new();
    let mut read = 0u64;
    for (i, line) in reader.split(b'\n').enumerate() {
        let line_no = i as u64 + 1;
        let bytes = line.map_err(|source| ProfileError::Io {
            file: file.clone(),
            source,
        })?;
        read += bytes.len() as u64 + 1;
        if read > MAX_CSV_BYTES + 1 || zs.len() >= MAX_CSV_ROWS {
            return Err(too_large());
        }
        let text = String::from_utf8_lossy(&bytes);
        let text = text.trim();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = text
            .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
            .filter(|c| !c.is_empty())
            .collect();
        let Some(cell) = cells.get(column - 1) else {
            if zs.is_empty() && cells.iter().all(|c| c.parse::<f64>().is_err()) {
                continue; // a header line
            }
            return Err(ProfileError::CsvMissingColumn {
                file,
                line: line_no,
                found: cells.len(),
            });
        };
        if zs.is_empty() && cell.parse::<f64>().is_err() {
            continue; // a header line
        }
        zs.push(parse_cell(&file, line_no, column, cell)? * metres_per_unit);
    }
    if zs.len() < 2 {
        return Err(ProfileError::CsvTooFewRows {
            file,
            rows: zs.len(),
        });
    }
    let xs = (0..zs.len())
        .map(|k| start_m + k as f64 * spacing_m)
        .collect();
    Ok((xs, zs))
}

/// The size error of `path`.
fn too_large(path: &Path) -> ProfileError {
    ProfileError::CsvTooLarge {
        file: path.to_path_buf(),
        max_bytes: MAX_CSV_BYTES,
        max_rows: MAX_CSV_ROWS,
    }
}

/// `path` opened for reading, refused at once when it is a regular file
/// larger than [`MAX_CSV_BYTES`] (devices and pipes are counted while read).
fn open_bounded(path: &Path) -> Result<std::fs::File> {
    let handle = std::fs::File::open(path).map_err(|source| ProfileError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    if let Ok(meta) = handle.metadata() {
        if meta.is_file() && meta.len() > MAX_CSV_BYTES {
            return Err(too_large(path));
        }
    }
    Ok(handle)
}

/// The most bytes a profile CSV file may have (200 MB: a 1 mm-sampled
/// profile of several kilometres).
pub const MAX_CSV_BYTES: u64 = 200_000_000;

/// The most data rows a profile CSV file may have.
pub const MAX_CSV_ROWS: usize = 5_000_000;

/// A reader that stops (with an error) after `remaining` bytes.
struct Limited<R> {
    inner: R,
    remaining: u64,
}

impl<R: std::io::Read> std::io::Read for Limited<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.remaining == 0 {
            return Err(std::io::Error::other("size limit reached"));
        }
        let n = buf
            .len()
            .min(self.remaining.min(usize::MAX as u64) as usize);
        let got = self.inner.read(&mut buf[..n])?;
        self.remaining -= got as u64;
        Ok(got)
    }
}

/// Metres per unit of a header cell (`x [m]`, `z (mm)`, `z_mm`), 1 without
/// a unit; an unknown unit is an error.
fn header_unit(file: &Path, line: u64, column: usize, cell: &str) -> Result<f64> {
    let c = cell.trim();
    let refuse = |unit: &str| ProfileError::CsvUnit {
        file: file.to_path_buf(),
        line,
        column,
        unit: unit.to_string(),
    };
    if let (Some(a), true) = (c.find(['[', '(']), c.ends_with([']', ')'])) {
        let unit = c[a + 1..c.len() - 1].trim();
        return metres_per(unit).ok_or_else(|| refuse(unit));
    }
    // `z_mm`, `z_mm_left`: any `_`-separated word that is a unit
    for unit in c.split('_').skip(1) {
        if let Some(f) = metres_per(unit) {
            return Ok(f);
        }
        if ["in", "inch", "ft", "mil", "yd", "mi"].contains(&unit) {
            return Err(refuse(unit));
        }
    }
    Ok(1.0)
}

/// Metres per `unit` for the length units the reader converts.
fn metres_per(unit: &str) -> Option<f64> {
    Some(match unit {
        "m" => 1.0,
        "mm" => 1e-3,
        "cm" => 1e-2,
        "km" => 1e3,
        "um" | "µm" | "μm" => 1e-6,
        _ => return None,
    })
}

fn parse_cell(file: &Path, line: u64, column: usize, cell: &str) -> Result<f64> {
    let value: f64 = cell.parse().map_err(|_| ProfileError::CsvBadNumber {
        file: file.to_path_buf(),
        line,
        column,
        cell: cell.to_string(),
    })?;
    if !value.is_finite() {
        return Err(ProfileError::CsvNonFinite {
            file: file.to_path_buf(),
            line,
            column,
            value,
        });
    }
    Ok(value)
}

/// Maps a csv-crate error to ours, keeping I/O errors (e.g. missing file) distinct.
fn csv_error(file: &Path, e: csv::Error) -> ProfileError {
    let line = e.position().map_or(0, |p| p.line());
    let message = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(source) => ProfileError::Io {
            file: file.to_path_buf(),
            source,
        },
        _ => ProfileError::Csv {
            file: file.to_path_buf(),
            line,
            message,
        },
    }
}
