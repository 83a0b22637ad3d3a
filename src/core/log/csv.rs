//! Delimited text logs, plain or gzip-compressed, read as a stream.
//!
//! Detection, from the first lines that are not `#` comments: a UTF-8 BOM is dropped; the
//! delimiter is the one of `,` `;` tab that appears the same non-zero number of times on every
//! sniffed line, otherwise runs of spaces; the first line is a header when one of its cells is not
//! a number. The time column, unless named, is a header cell called like `t`, `time`, `t_s`,
//! `timestamp` (a `_ms`, `_us` or `_ns` suffix scales it to seconds). The data column, unless named,
//! is the first numeric column that is not the time column.

use super::{BadRows, ColumnSel, LoadError, LoadOptions, RawColumn};
use flate2::read::MultiGzDecoder;
use std::fs::File;
use std::io::{BufRead, BufReader, Cursor, Read};
use std::path::Path;

const SNIFF_LINES: usize = 64;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Delim {
    Byte(u8),
    Whitespace,
}

/// The file as a stream of bytes (gzip by its magic bytes). A gzip stream is
/// decompressed on a thread of its own, ahead of the parse ([`Inflated`]), unless rayon is
/// limited to one thread (`RAYON_NUM_THREADS=1`: then everything runs on the caller's).
fn open(path: &Path) -> Result<Box<dyn BufRead>, LoadError> {
    let mut f = File::open(path).map_err(|e| LoadError::io(path, e))?;
    let mut magic = [0u8; 2];
    let n = f.read(&mut magic).map_err(|e| LoadError::io(path, e))?;
    drop(f);
    let f = File::open(path).map_err(|e| LoadError::io(path, e))?;
    if n == 2 && magic == [0x1f, 0x8b] {
        let gz = MultiGzDecoder::new(BufReader::with_capacity(1 << 16, f));
        if rayon::current_num_threads() > 1 {
            Ok(Box::new(Inflated::spawn(gz)))
        } else {
            Ok(Box::new(BufReader::with_capacity(1 << 16, gz)))
        }
    } else {
        Ok(Box::new(BufReader::with_capacity(1 << 16, f)))
    }
}

/// Blocks of decompressed bytes handed from the inflating thread to the parse.
const INFLATED_BLOCK: usize = 1 << 20;

/// A gzip stream inflated on its own thread, [`INFLATED_BLOCK`] bytes at a time, at most 16
/// blocks ahead of the reader (a bounded channel): decompression overlaps the parse. An error
/// of the stream reaches the reader where it happened; dropping the reader stops the thread at
/// its next block.
struct Inflated {
    rx: std::sync::mpsc::Receiver<std::io::Result<Vec<u8>>>,
    cur: Vec<u8>,
    pos: usize,
    done: bool,
}

impl Inflated {
    fn spawn<R: Read + Send + 'static>(mut src: R) -> Self {
        let (tx, rx) = std::sync::mpsc::sync_channel(16);
        std::thread::spawn(move || {
            loop {
                let mut block = vec![0u8; INFLATED_BLOCK];
                let mut filled = 0;
                while filled < block.len() {
                    match src.read(&mut block[filled..]) {
                        Ok(0) => break,
                        Ok(n) => filled += n,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                        Err(e) => {
                            let _ = tx.send(Err(e));
                            return;
                        }
                    }
                }
                if filled == 0 {
                    return;
                }
                block.truncate(filled);
                if tx.send(Ok(block)).is_err() {
                    return; // the reader is gone
                }
            }
        });
        Inflated {
            rx,
            cur: Vec::new(),
            pos: 0,
            done: false,
        }
    }
}

impl Read for Inflated {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let b = self.fill_buf()?;
        let n = b.len().min(out.len());
        out[..n].copy_from_slice(&b[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for Inflated {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        while self.pos == self.cur.len() && !self.done {
            match self.rx.recv() {
                Ok(Ok(b)) => {
                    self.cur = b;
                    self.pos = 0;
                }
                Ok(Err(e)) => {
                    self.done = true;
                    return Err(e);
                }
                Err(_) => self.done = true, // the stream ended
            }
        }
        Ok(&self.cur[self.pos..])
    }

    fn consume(&mut self, n: usize) {
        self.pos = (self.pos + n).min(self.cur.len());
    }
}

fn read_err(path: &Path, e: std::io::Error) -> LoadError {
    match e.kind() {
        std::io::ErrorKind::UnexpectedEof | std::io::ErrorKind::InvalidInput => {
            LoadError::format(path, format!("truncated or corrupt gzip stream ({e})"))
        }
        std::io::ErrorKind::InvalidData => {
            LoadError::format(path, format!("corrupt compressed data ({e})"))
        }
        _ => LoadError::io(path, e),
    }
}

fn is_comment_or_blank(line: &[u8]) -> bool {
    let t = line.trim_ascii();
    t.is_empty() || t[0] == b'#'
}

fn split_line(line: &[u8], d: Delim) -> Vec<&[u8]> {
    cells(line, d).collect()
}

/// The cells of a line (trimmed; runs of whitespace are one separator), without allocating.
fn cells(line: &[u8], d: Delim) -> impl Iterator<Item = &[u8]> {
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    let (sep, ws) = match d {
        Delim::Byte(b) => (b, false),
        Delim::Whitespace => (b' ', true),
    };
    line.split(move |c| {
        if ws {
            c.is_ascii_whitespace()
        } else {
            *c == sep
        }
    })
    .map(|f| f.trim_ascii())
    .filter(move |f| !ws || !f.is_empty())
}

/// The byte ranges of cells 0..=`last` of a line into `out` (None past the line's end), read
/// no further than cell `last`.
fn pick_cells(line: &[u8], d: Delim, last: usize, out: &mut Vec<Option<(usize, usize)>>) {
    out.clear();
    out.resize(last + 1, None);
    if let Delim::Byte(sep) = d {
        // the separators found by memchr, the cells trimmed as `cells` trims them
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        let mut start = 0;
        let ends = memchr::memchr_iter(sep, line).chain(std::iter::once(line.len()));
        for (slot, end) in out.iter_mut().zip(ends) {
            let cell = &line[start..end];
            let lead = cell.len() - cell.trim_ascii_start().len();
            let trimmed = cell.trim_ascii();
            *slot = Some((start + lead, start + lead + trimmed.len()));
            start = end + 1;
        }
        return;
    }
    let base = line.as_ptr() as usize;
    for (slot, c) in out.iter_mut().zip(cells(line, d)) {
        let start = c.as_ptr() as usize - base;
        *slot = Some((start, start + c.len()));
    }
}

/// Parses a cell as a number; quotes around it are allowed.
fn parse_num(cell: &[u8]) -> Option<f64> {
    let c = cell.trim_ascii();
    let c = c
        .strip_prefix(b"\"")
        .and_then(|c| c.strip_suffix(b"\""))
        .unwrap_or(c);
    // fast-float2: correctly rounded like std's parse, so the same values, in about half the
    // time; what it refuses std still reads
    fast_float2::parse::<f64, _>(c)
        .ok()
        .or_else(|| std::str::from_utf8(c).ok()?.parse::<f64>().ok())
}

fn cell_name(cell: &[u8]) -> String {
    let s = String::from_utf8_lossy(cell.trim_ascii()).into_owned();
    s.trim_matches('"').trim().to_string()
}

fn detect_delim(lines: &[Vec<u8>]) -> Delim {
    let mut best: Option<(usize, u8)> = None;
    for cand in [b',', b';', b'\t'] {
        let counts: Vec<usize> = lines
            .iter()
            .map(|l| l.iter().filter(|c| **c == cand).count())
            .collect();
        let first = counts[0];
        if first > 0 && counts.iter().all(|c| *c == first) && best.is_none_or(|(n, _)| first > n) {
            best = Some((first, cand));
        }
    }
    if best.is_none() {
        // a ragged file: take the delimiter most lines have at all
        for cand in [b',', b';', b'\t'] {
            let with = lines.iter().filter(|l| l.contains(&cand)).count();
            if with * 2 > lines.len() {
                return Delim::Byte(cand);
            }
        }
    }
    best.map(|(_, c)| Delim::Byte(c))
        .unwrap_or(Delim::Whitespace)
}

/// Time-column name → factor to seconds.
pub(crate) fn time_name_scale(name: &str) -> Option<f64> {
    let n = name.trim().to_ascii_lowercase();
    let (base, scale) = if let Some(b) = n.strip_suffix("_ns") {
        (b.to_string(), 1e-9)
    } else if let Some(b) = n.strip_suffix("_us") {
        (b.to_string(), 1e-6)
    } else if let Some(b) = n.strip_suffix("_ms") {
        (b.to_string(), 1e-3)
    } else if let Some(b) = n.strip_suffix("_s").or_else(|| n.strip_suffix("[s]")) {
        (b.trim().to_string(), 1.0)
    } else if let Some(b) = n.strip_suffix("(s)") {
        (b.trim().to_string(), 1.0)
    } else {
        (n.clone(), 1.0)
    };
    matches!(
        base.as_str(),
        "t" | "time" | "timestamp" | "sec" | "secs" | "seconds" | "%time" | "stamp"
    )
    .then_some(scale)
}

fn resolve(
    path: &Path,
    sel: &ColumnSel,
    header: Option<&[String]>,
    ncols: usize,
    what: &str,
) -> Result<usize, LoadError> {
    match sel {
        ColumnSel::Index(i) => {
            if *i < ncols {
                Ok(*i)
            } else {
                Err(LoadError::format(
                    path,
                    format!(
                        "{what} index {i} does not exist: the file has {ncols} column(s), indices 0..{}",
                        ncols.saturating_sub(1)
                    ),
                ))
            }
        }
        ColumnSel::Name(n) => match header {
            Some(h) => h.iter().position(|c| c == n).ok_or_else(|| {
                LoadError::format(
                    path,
                    format!("{what} '{n}' not found; the columns are: {}", h.join(", ")),
                )
            }),
            None => Err(LoadError::format(
                path,
                format!(
                    "{what} '{n}' given by name, but the file has no header row; use a 0-based index"
                ),
            )),
        },
    }
}

/// The next line without its line ending (and, for the first line, without a UTF-8 BOM);
/// None at the end of the file.
fn next_line(
    reader: &mut dyn BufRead,
    path: &Path,
    first: bool,
) -> Result<Option<Vec<u8>>, LoadError> {
    let mut buf = Vec::new();
    let n = reader
        .read_until(b'\n', &mut buf)
        .map_err(|e| read_err(path, e))?;
    if n == 0 {
        return Ok(None);
    }
    if first && buf.starts_with(b"\xEF\xBB\xBF") {
        buf.drain(..3);
    }
    while buf.last().is_some_and(|c| *c == b'\n' || *c == b'\r') {
        buf.pop();
    }
    Ok(Some(buf))
}

/// The header names of a delimited file (None without a header row), for choosing several
/// columns at once.
pub(crate) fn header_names(path: &Path) -> Result<Option<Vec<String>>, LoadError> {
    let mut reader = open(path)?;
    let mut lines: Vec<Vec<u8>> = Vec::new();
    let mut first = true;
    while lines.len() < 8 {
        let Some(buf) = next_line(&mut *reader, path, first)? else {
            break;
        };
        first = false;
        if !is_comment_or_blank(&buf) {
            lines.push(buf);
        }
    }
    let Some(first) = lines.first() else {
        return Err(LoadError::format(path, "empty file: no data rows"));
    };
    let delim = detect_delim(&lines);
    let cells = split_line(first, delim);
    let has_header = cells
        .iter()
        .any(|c| !c.is_empty() && parse_num(c).is_none());
    Ok(has_header.then(|| cells.iter().map(|c| cell_name(c)).collect()))
}

pub(crate) fn read_column(path: &Path, opts: &LoadOptions) -> Result<RawColumn, LoadError> {
    read_columns(path, opts, std::slice::from_ref(&opts.column))?
        .pop()
        .ok_or_else(|| LoadError::format(path, "no column read"))
}

/// One column being read: where it is, what it is called, what has been read.
struct Acc {
    col: usize,
    column: String,
    values: Vec<f64>,
    time: Option<Vec<f64>>,
    bad: BadRows,
    /// time stamps of rows whose data cell was bad (files with a time column)
    dropped_times: Vec<f64>,
}

impl Acc {
    /// A column like this one, with nothing read yet.
    fn empty_like(&self) -> Acc {
        Acc {
            col: self.col,
            column: self.column.clone(),
            values: Vec::new(),
            time: self.time.as_ref().map(|_| Vec::new()),
            bad: BadRows::default(),
            dropped_times: Vec::new(),
        }
    }

    /// What `next` read from the lines after this one's, its line numbers counted on from
    /// `base`.
    fn append(&mut self, next: Acc, base: u64) {
        self.values.extend_from_slice(&next.values);
        if let (Some(t), Some(n)) = (self.time.as_mut(), next.time) {
            t.extend_from_slice(&n);
        }
        self.dropped_times.extend_from_slice(&next.dropped_times);
        self.bad.append(next.bad, base);
    }

    /// A bad data cell at line `line`: a dropped row, its stamp kept where it has one.
    fn drop_cell(&mut self, line: u64, why: String, t: Option<f64>, time_scale: f64) {
        self.bad.push(line, why);
        if self.time.is_some()
            && let Some(tv) = t.filter(|v| v.is_finite())
        {
            self.dropped_times.push(tv * time_scale);
        }
    }

    /// A row's data cell, its time stamp as parsed (None: missing or not a number), and (for
    /// the message) its cell count.
    fn take(
        &mut self,
        line: u64,
        cell: Option<&[u8]>,
        t: Option<f64>,
        time_scale: f64,
        count: &dyn Fn() -> usize,
    ) {
        let (data_col, column) = (self.col, &self.column);
        let v = match cell {
            None => {
                let why = format!("row has {} cell(s), column {data_col} missing", count());
                self.drop_cell(line, why, t, time_scale);
                return;
            }
            Some(c) => match parse_num(c) {
                Some(v) if v.is_finite() => v,
                Some(v) => {
                    let why = format!("{v} in column '{column}'");
                    self.drop_cell(line, why, t, time_scale);
                    return;
                }
                None if c.is_empty() => {
                    let why = format!("empty cell in column '{column}'");
                    self.drop_cell(line, why, t, time_scale);
                    return;
                }
                None => {
                    let why = format!(
                        "'{}' in column '{column}' is not a number",
                        String::from_utf8_lossy(&c[..c.len().min(40)])
                    );
                    self.drop_cell(line, why, t, time_scale);
                    return;
                }
            },
        };
        if let Some(times) = self.time.as_mut() {
            match t {
                Some(tv) if tv.is_finite() => times.push(tv * time_scale),
                _ => {
                    self.bad.push(line, "bad or missing timestamp".into());
                    return;
                }
            }
        }
        self.values.push(v);
    }
}

/// Several columns of a text log in one pass (each as [`read_column`] reads it alone: its own
/// bad rows skipped, its own time stamps), `sels[i]` choosing column i (None: the first numeric
/// non-time column).
pub(crate) fn read_columns(
    path: &Path,
    opts: &LoadOptions,
    sels: &[Option<ColumnSel>],
) -> Result<Vec<RawColumn>, LoadError> {
    let mut reader = open(path)?;
    // Sniff: keep the first lines (comments included, to replay them).
    let mut prefix: Vec<Vec<u8>> = Vec::new();
    let mut data_lines: Vec<usize> = Vec::new();
    let mut line_no = 0u64;
    while data_lines.len() < SNIFF_LINES {
        let Some(buf) = next_line(&mut *reader, path, line_no == 0)? else {
            break;
        };
        line_no += 1;
        if buf.contains(&0) {
            return Err(LoadError::Line {
                path: path.to_path_buf(),
                line: line_no,
                msg: "binary data (NUL bytes): not a text log".into(),
            });
        }
        if !is_comment_or_blank(&buf) {
            data_lines.push(prefix.len());
        }
        prefix.push(buf);
    }
    if data_lines.is_empty() {
        return Err(LoadError::format(
            path,
            if line_no == 0 {
                "empty file: no data rows"
            } else {
                "no data rows (only comments or blank lines)"
            },
        ));
    }
    let sniff: Vec<Vec<u8>> = data_lines.iter().map(|i| prefix[*i].clone()).collect();
    let delim = detect_delim(&sniff);
    let first = split_line(&sniff[0], delim);
    let has_header = first
        .iter()
        .any(|c| !c.is_empty() && parse_num(c).is_none());
    let header: Option<Vec<String>> =
        has_header.then(|| first.iter().map(|c| cell_name(c)).collect());
    if has_header && sniff.len() == 1 {
        return Err(LoadError::format(path, "a header row but no data rows"));
    }
    let ncols = first.len();
    let first_data = if has_header { &sniff[1] } else { &sniff[0] };
    let first_data_cells = split_line(first_data, delim);

    // Time column.
    let mut time_scale = 1.0;
    let time_col = match &opts.time_column {
        Some(sel) => {
            let i = resolve(path, sel, header.as_deref(), ncols, "time column")?;
            if let Some(h) = &header {
                time_scale = time_name_scale(&h[i]).unwrap_or(1.0);
            }
            Some(i)
        }
        None => header.as_ref().and_then(|h| {
            h.iter().enumerate().find_map(|(i, n)| {
                time_name_scale(n).map(|s| {
                    time_scale = s;
                    i
                })
            })
        }),
    };
    // Data columns.
    let mut accs = Vec::with_capacity(sels.len());
    for sel in sels {
        let data_col = match sel {
            Some(sel) => resolve(path, sel, header.as_deref(), ncols, "column")?,
            None => (0..first_data_cells.len())
                .find(|i| Some(*i) != time_col && parse_num(first_data_cells[*i]).is_some())
                .ok_or_else(|| {
                    LoadError::format(path, "no numeric data column found in the first data row")
                })?,
        };
        if Some(data_col) == time_col {
            return Err(LoadError::format(
                path,
                "the data column and the time column are the same",
            ));
        }
        let column = header
            .as_ref()
            .and_then(|h| h.get(data_col).cloned())
            .unwrap_or_else(|| format!("column {data_col}"));
        accs.push(Acc {
            col: data_col,
            column,
            values: Vec::new(),
            time: time_col.map(|_| Vec::new()),
            bad: BadRows::default(),
            dropped_times: Vec::new(),
        });
    }
    let last = accs
        .iter()
        .map(|a| a.col)
        .chain(time_col)
        .max()
        .unwrap_or(0);

    // Estimate the row count from the file size and the sniffed lines (a compressed file is
    // assumed to expand 4×) and refuse what cannot fit, rather than be killed half-way.
    if let Ok(meta) = std::fs::metadata(path) {
        let sniffed: usize = prefix.iter().map(|l| l.len() + 1).sum::<usize>().max(1);
        let per_line = sniffed as f64 / prefix.len().max(1) as f64;
        let gz = path.to_string_lossy().ends_with(".gz");
        let bytes = meta.len() as f64 * if gz { 4.0 } else { 1.0 };
        let rows = bytes / per_line.max(1.0);
        let per_row = accs.len() as f64 * if time_col.is_some() { 16.0 } else { 8.0 };
        // growth by doubling can briefly hold 1.5× the final vectors
        super::check_memory(path, (rows * per_row * 1.5) as u128)?;
    }
    let lines = Lines {
        path,
        delim,
        time_col,
        time_scale,
        last,
        cancel: opts.cancel.as_ref(),
    };
    // Replay the sniffed lines, then stream the rest.
    let skip_first_data = has_header;
    let mut seen_data = false;
    let mut ln = 0u64;
    let mut picked = Vec::with_capacity(last + 1);
    for l in &prefix {
        ln += 1;
        if is_comment_or_blank(l) {
            continue;
        }
        if !seen_data {
            seen_data = true;
            if skip_first_data {
                continue;
            }
        }
        lines.take(&mut accs, &mut picked, ln, l);
    }
    if rayon::current_num_threads() > 1 {
        lines.pieces(&mut *reader, &mut accs, ln)?;
    } else {
        lines.stream(&mut *reader, &mut accs, ln)?;
    }
    accs.into_iter()
        .map(|a| {
            let mut warnings = Vec::new();
            let dropped = a.bad.count as usize;
            a.bad.finish(path, a.values.len(), &mut warnings)?;
            Ok(RawColumn {
                values: a.values,
                column: a.column,
                time: a.time,
                warnings,
                dropped,
                dropped_times: a.dropped_times,
            })
        })
        .collect()
}

/// The rest of a text log after the sniffed lines is cut into pieces of about this many bytes
/// (each ending at a line end), parsed on rayon's threads, two pieces a thread at a time.
const PIECE: u64 = 4 << 20;

/// How the lines of one file are cut into cells and taken into its columns.
struct Lines<'a> {
    path: &'a Path,
    delim: Delim,
    time_col: Option<usize>,
    time_scale: f64,
    /// the last cell index any column needs
    last: usize,
    cancel: Option<&'a crate::core::cancel::Cancel>,
}

impl Lines<'_> {
    /// Line `ln` (its line ending stripped) into every column.
    fn take(&self, accs: &mut [Acc], picked: &mut Vec<Option<(usize, usize)>>, ln: u64, l: &[u8]) {
        pick_cells(l, self.delim, self.last, picked);
        let cell = |i: usize| picked[i].map(|(a, b)| &l[a..b]);
        // parsed once for every column
        let t = self.time_col.and_then(cell).and_then(parse_num);
        for a in accs.iter_mut() {
            a.take(ln, cell(a.col), t, self.time_scale, &|| {
                cells(l, self.delim).count()
            });
        }
    }

    /// Every line of `reader` to its end into the columns, numbered on from `ln` (the line
    /// before the first); returns the last line's number.
    fn stream(
        &self,
        reader: &mut dyn BufRead,
        accs: &mut [Acc],
        mut ln: u64,
    ) -> Result<u64, LoadError> {
        let path = self.path;
        let mut picked = Vec::with_capacity(self.last + 1);
        let mut buf = Vec::with_capacity(256);
        loop {
            buf.clear();
            let n = reader
                .read_until(b'\n', &mut buf)
                .map_err(|e| read_err(path, e))?;
            if n == 0 {
                return Ok(ln);
            }
            ln += 1;
            if ln.is_multiple_of(crate::core::cancel::CHECK_EVERY as u64)
                && crate::core::cancel::cancelled(self.cancel)
            {
                return Err(LoadError::cancelled(path));
            }
            while buf.last().is_some_and(|c| *c == b'\n' || *c == b'\r') {
                buf.pop();
            }
            if is_comment_or_blank(&buf) {
                continue;
            }
            // one scan for both: a NUL (binary data) or a quote (a quoted field)
            let odd = memchr::memchr2(0, b'"', &buf).is_some();
            if odd && memchr::memchr(0, &buf).is_some() {
                return Err(LoadError::Line {
                    path: path.to_path_buf(),
                    line: ln,
                    msg: "binary data (NUL bytes): not a text log".into(),
                });
            }
            if let Delim::Byte(d) = self.delim
                && odd
            {
                // quoted fields: let the csv crate split this line
                let mut rdr = ::csv::ReaderBuilder::new()
                    .delimiter(d)
                    .has_headers(false)
                    .flexible(true)
                    .from_reader(Cursor::new(&buf[..]));
                let mut rec = ::csv::ByteRecord::new();
                if rdr.read_byte_record(&mut rec).unwrap_or(false) {
                    let cells: Vec<&[u8]> = rec.iter().collect();
                    let t = self
                        .time_col
                        .and_then(|tc| cells.get(tc).copied())
                        .and_then(parse_num);
                    for a in accs.iter_mut() {
                        let cell = cells.get(a.col).copied();
                        a.take(ln, cell, t, self.time_scale, &|| cells.len());
                    }
                }
                continue;
            }
            self.take(accs, &mut picked, ln, &buf);
        }
    }

    /// Every line of `reader` into the columns, as [`Self::stream`] reads them, but in pieces
    /// of [`PIECE`] bytes cut after a line end, a batch of them parsed at once on rayon's
    /// threads into columns of their own and joined in order: the values, stamps, dropped rows
    /// and line numbers are those of one pass (`ln` is the line before the first). The reader
    /// (for gzip, the inflating thread behind it) runs between batches. A read error comes
    /// after the whole lines read before it, as in one pass.
    fn pieces(&self, reader: &mut dyn BufRead, accs: &mut [Acc], ln: u64) -> Result<(), LoadError> {
        use rayon::prelude::*;
        let batch = 2 * rayon::current_num_threads();
        let mut base = ln;
        let mut spare: Vec<Vec<u8>> = Vec::new();
        loop {
            if crate::core::cancel::cancelled(self.cancel) {
                return Err(LoadError::cancelled(self.path));
            }
            let mut pieces: Vec<Vec<u8>> = Vec::with_capacity(batch);
            let mut failed = None;
            while pieces.len() < batch {
                let mut p = spare.pop().unwrap_or_default();
                p.clear();
                let got = (&mut *reader)
                    .take(PIECE)
                    .read_to_end(&mut p)
                    .and_then(|_| reader.read_until(b'\n', &mut p));
                if let Err(e) = got {
                    // keep the whole lines read before the error
                    let keep = memchr::memrchr(b'\n', &p).map_or(0, |i| i + 1);
                    p.truncate(keep);
                    pieces.push(p);
                    failed = Some(read_err(self.path, e));
                    break;
                }
                if p.is_empty() {
                    break;
                }
                pieces.push(p);
            }
            if pieces.iter().all(|p| p.is_empty()) && failed.is_none() {
                return Ok(());
            }
            let done: Vec<Result<(Vec<Acc>, u64), LoadError>> = pieces
                .par_iter()
                .map(|p| {
                    let mut mine: Vec<Acc> = accs.iter().map(Acc::empty_like).collect();
                    let lines = self.stream(&mut p.as_slice(), &mut mine, 0)?;
                    Ok((mine, lines))
                })
                .collect();
            for part in done {
                let (mine, lines) = part.map_err(|e| match e {
                    LoadError::Line { path, line, msg } => LoadError::Line {
                        path,
                        line: line + base,
                        msg,
                    },
                    e => e,
                })?;
                for (a, m) in accs.iter_mut().zip(mine) {
                    a.append(m, base);
                }
                base += lines;
            }
            if let Some(e) = failed {
                return Err(e);
            }
            let last = pieces.len() < batch;
            spare.extend(pieces);
            if last {
                return Ok(());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The split the reader made before it streamed (one Vec per line): the reference.
    fn reference_split(line: &[u8], d: Delim) -> Vec<&[u8]> {
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        match d {
            Delim::Byte(b) => line
                .split(move |c| *c == b)
                .map(|f| f.trim_ascii())
                .collect(),
            Delim::Whitespace => line
                .split(|c| c.is_ascii_whitespace())
                .filter(|f| !f.is_empty())
                .collect(),
        }
    }

    /// The streaming reader's cells are the ones the whole split gives, for every delimiter,
    /// short rows, empty and padded cells, runs of whitespace and a trailing CR.
    #[test]
    fn picked_cells_are_those_of_the_whole_split() {
        let lines: [&[u8]; 8] = [
            b"0.01,0.35,-0.3",
            b" 1 , 2 ,3\r",
            b"1,,3",
            b"1",
            b"",
            b"1;2;3;4",
            b"  1 \t 2   3  ",
            b"a\tb\t\tc",
        ];
        for d in [
            Delim::Byte(b','),
            Delim::Byte(b';'),
            Delim::Byte(b'\t'),
            Delim::Whitespace,
        ] {
            for l in lines {
                let all = reference_split(l, d);
                assert_eq!(split_line(l, d), all);
                let mut picked = Vec::new();
                for last in 0..5 {
                    pick_cells(l, d, last, &mut picked);
                    assert_eq!(picked.len(), last + 1);
                    for (i, p) in picked.iter().enumerate() {
                        let got = p.map(|(a, b)| &l[a..b]);
                        assert_eq!(got, all.get(i).copied(), "{l:?} {d:?} cell {i} of {last}");
                    }
                }
                assert_eq!(cells(l, d).count(), all.len());
            }
        }
    }
}
