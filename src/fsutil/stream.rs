//! An output written while it is produced (the trace and events of a long run), with the
//! same guarantees as [`super::write`]: a regular file is written into a temporary file next
//! to it and renamed over it only by [`StreamingOutput::finish`], so a run that fails or is
//! killed leaves the old file as it was; a device, a FIFO or standard output is written
//! through as the bytes come. Memory stays that of one buffer, whatever the length.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::PathBuf;

use super::FileError;
use super::resolve::{Destination, OutputFile, resolve};
use super::write::{commit_all, failed, open_temporary, rename_file, seal};

/// Buffer between the writer and the file: large enough that a trace row costs no system
/// call, small enough to be nothing next to a run.
const BUFFER: usize = 1 << 16;

/// An output being written; see the module documentation. Dropping it unfinished removes a
/// regular file's temporary file (the target is unchanged).
#[derive(Debug)]
pub struct StreamingOutput {
    output: OutputFile,
    sink: Sink,
    /// The first write error, reported by `finish` (later writes are not attempted).
    error: Option<io::Error>,
}

#[derive(Debug)]
enum Sink {
    Stdout(BufWriter<io::Stdout>),
    Through(BufWriter<File>),
    Regular {
        out: BufWriter<File>,
        target: PathBuf,
        temp: PathBuf,
        // Boxed: the metadata is large next to the other variants.
        existing: Option<Box<fs::Metadata>>,
    },
    /// Finished (or failed and cleaned up).
    Closed,
}

/// Opens `output` for writing as its bytes are produced: resolves it as [`super::write`]
/// does (a symbolic link followed, a read-only file or a directory refused) and opens its
/// temporary file, device or FIFO now.
pub fn stream(output: &OutputFile) -> Result<StreamingOutput, FileError> {
    let sink = match resolve(output)? {
        Destination::Stdout => Sink::Stdout(BufWriter::with_capacity(BUFFER, io::stdout())),
        Destination::Through(path) => match OpenOptions::new().append(true).open(&path) {
            Ok(file) => Sink::Through(BufWriter::with_capacity(BUFFER, file)),
            Err(err) => return Err(failed(output, &err, "nothing was written to it")),
        },
        Destination::Regular { path, existing } => {
            let (file, temp) = open_temporary(output, &path, existing.as_ref())?;
            Sink::Regular {
                out: BufWriter::with_capacity(BUFFER, file),
                target: path,
                temp,
                existing: existing.map(Box::new),
            }
        }
    };
    Ok(StreamingOutput {
        output: output.clone(),
        sink,
        error: None,
    })
}

impl StreamingOutput {
    /// Completes the output: flushes it, and for a regular file syncs the temporary file and
    /// renames it over the target. After a write error nothing is committed: the regular file
    /// is unchanged (a device or standard output may hold part of the bytes).
    pub fn finish(mut self) -> Result<(), FileError> {
        let sink = std::mem::replace(&mut self.sink, Sink::Closed);
        let error = self.error.take();
        match sink {
            Sink::Stdout(mut out) => match error.map_or_else(|| out.flush(), Err) {
                Ok(()) => Ok(()),
                Err(err) => Err(failed(
                    &self.output,
                    &err,
                    "standard output may hold part of it",
                )),
            },
            Sink::Through(mut out) => match error.map_or_else(|| out.flush(), Err) {
                Ok(()) => Ok(()),
                Err(err) => Err(failed(
                    &self.output,
                    &err,
                    "the device or FIFO may have received part of it",
                )),
            },
            Sink::Regular {
                out,
                target,
                temp,
                existing,
            } => {
                let file =
                    match error.map_or_else(|| out.into_inner().map_err(|e| e.into_error()), Err) {
                        Ok(file) => file,
                        Err(err) => {
                            let _ = fs::remove_file(&temp);
                            return Err(failed(&self.output, &err, "the file is unchanged"));
                        }
                    };
                let prepared = seal(
                    &self.output,
                    &target,
                    temp,
                    file,
                    existing.as_deref(),
                    false,
                )?;
                commit_all(vec![prepared], &mut Vec::new(), &mut rename_file)
            }
            Sink::Closed => Ok(()),
        }
    }

    fn writer(&mut self) -> Option<&mut dyn Write> {
        match &mut self.sink {
            Sink::Stdout(out) => Some(out),
            Sink::Through(out) => Some(out),
            Sink::Regular { out, .. } => Some(out),
            Sink::Closed => None,
        }
    }
}

impl Write for StreamingOutput {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if let Some(err) = &self.error {
            return Err(io::Error::new(err.kind(), err.to_string()));
        }
        let result = match self.writer() {
            Some(out) => out.write(buf),
            None => Err(io::Error::other("the output is already finished")),
        };
        if let Err(err) = &result {
            self.error = Some(io::Error::new(err.kind(), err.to_string()));
        }
        result
    }

    fn flush(&mut self) -> io::Result<()> {
        match self.writer() {
            Some(out) => out.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for StreamingOutput {
    fn drop(&mut self) {
        if let Sink::Regular { temp, .. } = &self.sink {
            let _ = fs::remove_file(temp);
        }
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("rpl-stream-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn temporaries(dir: &std::path::Path) -> Vec<String> {
        fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect()
    }

    #[test]
    fn a_regular_file_changes_only_when_finished() {
        let dir = scratch("regular");
        let target = dir.join("trace.csv");
        fs::write(&target, "old\n").unwrap();
        let output = OutputFile::new("trace", &target);
        let mut stream = stream(&output).unwrap();
        for row in 0..100_000 {
            writeln!(stream, "{row}").unwrap();
        }
        // Written so far: into the temporary file, the target untouched.
        assert_eq!(fs::read_to_string(&target).unwrap(), "old\n");
        assert_eq!(temporaries(&dir).len(), 1);
        stream.finish().unwrap();
        let text = fs::read_to_string(&target).unwrap();
        assert_eq!(text.lines().count(), 100_000);
        assert_eq!(text.lines().last(), Some("99999"));
        assert!(temporaries(&dir).is_empty());
    }

    #[test]
    fn an_unfinished_stream_leaves_the_file_and_no_temporary() {
        let dir = scratch("dropped");
        let target = dir.join("trace.csv");
        fs::write(&target, "old\n").unwrap();
        let mut stream = stream(&OutputFile::new("trace", &target)).unwrap();
        stream.write_all(b"new\n").unwrap();
        drop(stream);
        assert_eq!(fs::read_to_string(&target).unwrap(), "old\n");
        assert!(temporaries(&dir).is_empty());
    }

    #[test]
    fn a_device_is_written_through_and_kept() {
        let mut stream = stream(&OutputFile::new("trace", "/dev/null")).unwrap();
        stream.write_all(&[b'x'; 1 << 20]).unwrap();
        stream.finish().unwrap();
        let meta = fs::metadata("/dev/null").unwrap();
        use std::os::unix::fs::FileTypeExt;
        assert!(meta.file_type().is_char_device());
    }

    #[test]
    fn a_write_error_is_reported_by_finish_and_the_file_is_unchanged() {
        // /dev/full refuses every write with ENOSPC: a device, so written through.
        let mut stream = stream(&OutputFile::new("trace", "/dev/full")).unwrap();
        let mut failed_once = false;
        for _ in 0..4 {
            failed_once |= stream.write_all(&[b'x'; BUFFER * 2]).is_err();
        }
        assert!(failed_once);
        let err = stream.finish().unwrap_err();
        assert!(err.to_string().contains("/dev/full"), "{err}");
    }
}
