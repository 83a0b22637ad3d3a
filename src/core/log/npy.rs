//! NumPy `.npy` files (format versions 1–3): float32 or float64, either byte order, 1-D, or 2-D in
//! C order with a column choice. The fast path for large logs: the data is converted in 1 MiB
//! chunks straight into the sample vector, so reading needs the array's size plus one chunk, and
//! the shape in the header is checked against the file's real size before anything is allocated.

use super::{ColumnSel, LoadError, RawColumn};
use std::fs::File;
use std::io::{BufReader, Read, Write};
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq)]
enum DType {
    F4,
    F8,
}

#[derive(Debug)]
struct Header {
    dtype: DType,
    big_endian: bool,
    shape: Vec<usize>,
    data_offset: u64,
}

fn parse_header(path: &Path, f: &mut impl Read) -> Result<Header, LoadError> {
    let bad = |m: &str| LoadError::format(path, format!("not a valid .npy file: {m}"));
    let mut magic = [0u8; 8];
    f.read_exact(&mut magic)
        .map_err(|_| bad("shorter than the 8-byte magic"))?;
    if &magic[..6] != b"\x93NUMPY" {
        return Err(bad("missing the \\x93NUMPY magic"));
    }
    let (hlen, off) = match magic[6] {
        1 => {
            let mut l = [0u8; 2];
            f.read_exact(&mut l).map_err(|_| bad("truncated header"))?;
            (u16::from_le_bytes(l) as usize, 10)
        }
        2 | 3 => {
            let mut l = [0u8; 4];
            f.read_exact(&mut l).map_err(|_| bad("truncated header"))?;
            (u32::from_le_bytes(l) as usize, 12)
        }
        v => return Err(bad(&format!("unsupported format version {v}"))),
    };
    if hlen > 1 << 20 {
        return Err(bad(&format!("header length {hlen} is implausible")));
    }
    let mut h = vec![0u8; hlen];
    f.read_exact(&mut h).map_err(|_| bad("truncated header"))?;
    let h = String::from_utf8_lossy(&h).into_owned();
    let field = |key: &str| -> Option<String> {
        let k = format!("'{key}':");
        let i = h.find(&k)? + k.len();
        Some(h[i..].trim_start().to_string())
    };
    let descr = field("descr").ok_or_else(|| bad("no 'descr' in header"))?;
    let descr = descr
        .strip_prefix('\'')
        .and_then(|d| d.split('\'').next())
        .ok_or_else(|| bad("unreadable 'descr'"))?;
    let (big_endian, dtype) = match descr {
        "<f8" | "=f8" => (false, DType::F8),
        ">f8" => (true, DType::F8),
        "<f4" | "=f4" => (false, DType::F4),
        ">f4" => (true, DType::F4),
        d => {
            return Err(LoadError::format(
                path,
                format!(
                    "unsupported .npy dtype '{d}': gyrolab reads float32 and float64 ('<f4', '>f4', '<f8', '>f8')"
                ),
            ));
        }
    };
    let fortran = field("fortran_order").ok_or_else(|| bad("no 'fortran_order' in header"))?;
    if fortran.starts_with("True") {
        return Err(LoadError::format(
            path,
            "Fortran-ordered .npy arrays are not supported; save with np.ascontiguousarray",
        ));
    }
    let shape = field("shape").ok_or_else(|| bad("no 'shape' in header"))?;
    let inner = shape
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| bad("unreadable 'shape'"))?;
    let shape: Vec<usize> = inner
        .split(',')
        .map(|s| s.trim())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().map_err(|_| bad("unreadable 'shape'")))
        .collect::<Result<_, _>>()?;
    Ok(Header {
        dtype,
        big_endian,
        shape,
        data_offset: (off + hlen) as u64,
    })
}

/// The number of columns of a 1-D (1) or 2-D array.
pub(crate) fn column_count(path: &Path) -> Result<usize, LoadError> {
    let file = File::open(path).map_err(|e| LoadError::io(path, e))?;
    let mut f = BufReader::new(file);
    let h = parse_header(path, &mut f)?;
    match h.shape.as_slice() {
        [_] => Ok(1),
        [_, c] => Ok(*c),
        s => Err(LoadError::format(
            path,
            format!("unsupported .npy shape {s:?}: gyrolab reads 1-D or 2-D arrays"),
        )),
    }
}

pub(crate) fn read_column(path: &Path, column: Option<&ColumnSel>) -> Result<RawColumn, LoadError> {
    let file = File::open(path).map_err(|e| LoadError::io(path, e))?;
    let file_len = file.metadata().map_err(|e| LoadError::io(path, e))?.len();
    let mut f = BufReader::with_capacity(1 << 20, file);
    let h = parse_header(path, &mut f)?;
    let (rows, cols) = match h.shape.as_slice() {
        [n] => (*n, 1usize),
        [n, c] => (*n, *c),
        s => {
            return Err(LoadError::format(
                path,
                format!("unsupported .npy shape {s:?}: gyrolab reads 1-D or 2-D arrays"),
            ));
        }
    };
    let col = match column {
        None => 0,
        Some(ColumnSel::Index(i)) if *i < cols => *i,
        Some(ColumnSel::Index(i)) => {
            return Err(LoadError::format(
                path,
                format!("column index {i} does not exist: the array has {cols} column(s)"),
            ));
        }
        Some(ColumnSel::Name(n)) => {
            return Err(LoadError::format(
                path,
                format!(".npy arrays have no column names; give a 0-based index instead of '{n}'"),
            ));
        }
    };
    let width = match h.dtype {
        DType::F4 => 4usize,
        DType::F8 => 8usize,
    };
    let need = (rows as u128) * (cols as u128) * (width as u128);
    let have = file_len.saturating_sub(h.data_offset) as u128;
    if need > have {
        return Err(LoadError::format(
            path,
            format!(
                "truncated .npy: the header promises {rows}×{cols} values ({need} bytes) but the file holds {have} bytes of data"
            ),
        ));
    }
    if cols == 0 || rows == 0 {
        return Err(LoadError::format(path, "the array is empty"));
    }
    // the samples as f64, and the Allan analysis's one spare slot
    super::check_memory(path, (rows as u128 + 1) * 8)?;
    let mut values: Vec<f64> = Vec::new();
    if cols == 1 && h.dtype == DType::F8 {
        // fast path: read the bytes straight into the samples. A zeroed allocation is fresh
        // pages the kernel has not mapped yet (no pass writing zeros), so the two reading
        // threads take its page faults in parallel; one spare slot: the Allan analysis turns
        // n rates into n + 1 phase points in place
        values = vec![0.0; rows + 1];
        values.truncate(rows);
        advise_huge_pages(&mut values);
        read_f64_parallel(path, h.data_offset, &mut values)?;
        let native_big = cfg!(target_endian = "big");
        if h.big_endian != native_big {
            for v in values.iter_mut() {
                *v = f64::from_bits(v.to_bits().swap_bytes());
            }
        }
    } else {
        values.try_reserve_exact(rows + 1).map_err(|_| {
            LoadError::format(path, format!("not enough memory for {rows} samples"))
        })?;
        advise_huge_pages(&mut values);
        let row_bytes = cols * width;
        let rows_per_chunk = ((1 << 20) / row_bytes).max(1);
        let mut buf = vec![0u8; rows_per_chunk * row_bytes];
        let mut left = rows;
        while left > 0 {
            let r = left.min(rows_per_chunk);
            let chunk = &mut buf[..r * row_bytes];
            f.read_exact(chunk).map_err(|e| LoadError::io(path, e))?;
            for row in chunk.chunks_exact(row_bytes) {
                let b = &row[col * width..(col + 1) * width];
                let v = match (h.dtype, h.big_endian) {
                    (DType::F8, false) => f64::from_le_bytes(b.try_into().unwrap_or([0; 8])),
                    (DType::F8, true) => f64::from_be_bytes(b.try_into().unwrap_or([0; 8])),
                    (DType::F4, false) => f32::from_le_bytes(b.try_into().unwrap_or([0; 4])) as f64,
                    (DType::F4, true) => f32::from_be_bytes(b.try_into().unwrap_or([0; 4])) as f64,
                };
                values.push(v);
            }
            left -= r;
        }
    }
    let mut bad = Vec::new();
    for (i, v) in values.iter().enumerate() {
        if !v.is_finite() {
            bad.push(i);
        }
    }
    let mut warnings = Vec::new();
    let bad_count = bad.len();
    if !bad.is_empty() {
        if bad.len() * 10 > values.len() {
            return Err(LoadError::format(
                path,
                format!(
                    "{} of {} values are NaN or infinite (first at index {})",
                    bad.len(),
                    values.len(),
                    bad[0]
                ),
            ));
        }
        let first: Vec<String> = bad.iter().take(5).map(|i| i.to_string()).collect();
        warnings.push(format!(
            "{} NaN/infinite value(s) dropped (indices {})",
            bad.len(),
            first.join(", ")
        ));
        values.retain(|v| v.is_finite());
    }
    Ok(RawColumn {
        values,
        column: if cols == 1 {
            "0".into()
        } else {
            format!("column {col}")
        },
        time: None,
        warnings,
        dropped: bad_count,
        dropped_times: Vec::new(),
    })
}

/// Asks the kernel to back a large, still untouched allocation with transparent huge pages.
///
/// A 10⁸-sample array is 200 000 page faults of 4 KiB, which cost more than reading the file;
/// with 2 MiB pages they are 400. This is advice only (`madvise(MADV_HUGEPAGE)` on the whole
/// pages of the vector's allocation, before they are touched): it changes no data and cannot fail in a way that
/// matters, so its result is ignored. One of gyrolab's two `unsafe` blocks (the other calls the
/// AVX2 kernel of the Hadamard and modified Allan sums, `allan::family`).
#[allow(unsafe_code)]
fn advise_huge_pages(v: &mut Vec<f64>) {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let bytes = v.capacity() * std::mem::size_of::<f64>();
        if bytes < 4 * HUGE {
            return;
        }
        let start = v.as_mut_ptr() as usize;
        let page = 4096;
        let lo = start.div_ceil(page) * page;
        let hi = (start + bytes) / page * page;
        if hi > lo {
            // SAFETY: [lo, hi) lies inside the vector's own allocation (its capacity), whole
            // pages only; MADV_HUGEPAGE is advisory and never changes the memory's contents.
            unsafe {
                libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = v;
}

/// Reads `out.len()` float64 values from `offset` of the file into `out`; long arrays in two
/// halves on two threads (each with its own file handle), which halves the page-fault time.
fn read_f64_parallel(path: &Path, offset: u64, out: &mut [f64]) -> Result<(), LoadError> {
    use std::io::{Seek, SeekFrom};
    let read_part = |start: usize, part: &mut [f64]| -> std::io::Result<()> {
        let mut f = File::open(path)?;
        f.seek(SeekFrom::Start(offset + 8 * start as u64))?;
        for chunk in part.chunks_mut(1 << 17) {
            f.read_exact(bytemuck::cast_slice_mut::<f64, u8>(chunk))?;
        }
        Ok(())
    };
    let r = if out.len() >= 1 << 20 {
        let half = out.len() / 2;
        let (a, b) = out.split_at_mut(half);
        let (ra, rb) = rayon::join(|| read_part(0, a), || read_part(half, b));
        ra.and(rb)
    } else {
        read_part(0, out)
    };
    r.map_err(|e| LoadError::io(path, e))
}

/// Writes a 1-D float64 little-endian `.npy` (used by the simulator).
pub fn write_f64(w: &mut dyn Write, data: &[f64]) -> std::io::Result<()> {
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({},), }}",
        data.len()
    );
    // pad so that magic(6)+version(2)+len(2)+header is a multiple of 64, ending in '\n'
    let total = 10 + header.len() + 1;
    let pad = (64 - total % 64) % 64;
    header.push_str(&" ".repeat(pad));
    header.push('\n');
    w.write_all(b"\x93NUMPY\x01\x00")?;
    w.write_all(&(header.len() as u16).to_le_bytes())?;
    w.write_all(header.as_bytes())?;
    let mut buf = Vec::with_capacity(8 * 8192);
    for chunk in data.chunks(8192) {
        buf.clear();
        for v in chunk {
            buf.extend_from_slice(&v.to_le_bytes());
        }
        w.write_all(&buf)?;
    }
    Ok(())
}
