//! Writing files without ever leaving a half-written one: everything goes to a temporary file in
//! the destination's directory, is flushed and synced, and is renamed into place only when
//! complete. A failure at any point removes the temporary file and leaves an existing destination
//! untouched.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Errors of [`atomic_write`], naming the destination.
#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot write: {source}")]
pub struct WriteError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

/// Writes `path` atomically with `fill`, which receives a buffered writer.
pub fn atomic_write(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let err = |source| WriteError {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let f = File::create(&tmp)?;
        let mut w = BufWriter::with_capacity(1 << 16, f);
        fill(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    Ok(())
}

/// A rate log as CSV: `t_s,rate` (and `true_rate` with the simulator's deterministic signal),
/// the format `gyrolab simulate` and the exercises write and every reader reads.
pub fn write_rate_csv(
    w: &mut dyn Write,
    y: &[f64],
    rate_hz: f64,
    truth: Option<&[f64]>,
) -> std::io::Result<()> {
    match truth {
        None => {
            writeln!(w, "t_s,rate")?;
            for (i, v) in y.iter().enumerate() {
                writeln!(w, "{},{}", i as f64 / rate_hz, v)?;
            }
        }
        Some(t) => {
            writeln!(w, "t_s,rate,true_rate")?;
            for (i, (v, tv)) in y.iter().zip(t).enumerate() {
                writeln!(w, "{},{},{}", i as f64 / rate_hz, v, tv)?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failure_half_way_keeps_the_old_file() {
        let dir = std::env::temp_dir().join(format!("gyrolab-export-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("out.txt");
        std::fs::write(&p, "old contents").unwrap();
        let r = atomic_write(&p, |w| {
            w.write_all(b"new half")?;
            Err(std::io::Error::other("disk full (simulated)"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old contents");
        // no temporary left behind
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1);
        atomic_write(&p, |w| w.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
