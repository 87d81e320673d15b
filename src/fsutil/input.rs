//! Reading user files: one helper for every command, with a size cap per kind of file, so that
//! `rpl run /dev/zero` stops after a few MiB instead of reading gigabytes. FIFOs and other
//! non-regular inputs are read too, up to the same cap. A UTF-8 byte order mark at the start is
//! dropped; invalid UTF-8 becomes U+FFFD (V+ files may hold stray bytes; the parser reports
//! them where they are).

use std::fs::{self, File};
use std::io::{self, Read};
use std::path::Path;

use super::FileError;
use super::resolve::{Kind, kind_of};

/// The largest program, module, robot, cell or test sidecar file RPL reads: 16 MiB, some 50
/// times a 10,000-line module.
pub const SOURCE_LIMIT: u64 = 16 * 1024 * 1024;

/// The largest trace or events file RPL reads (`rpl plot`, `rpl test`): 256 MiB, about three
/// hours of a six-joint arm's trace at the default 4 ms period.
pub const DATA_LIMIT: u64 = 256 * 1024 * 1024;

/// What an input file holds, which decides how much of it RPL reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    /// Text a person writes: programs and modules, robot, cell and test files
    /// ([`SOURCE_LIMIT`]).
    Source,
    /// Recorded data: traces and events ([`DATA_LIMIT`]).
    Data,
}

impl InputKind {
    /// The cap in bytes.
    pub fn limit(self) -> u64 {
        match self {
            InputKind::Source => SOURCE_LIMIT,
            InputKind::Data => DATA_LIMIT,
        }
    }

    fn limit_text(self) -> &'static str {
        match self {
            InputKind::Source => "16 MiB",
            InputKind::Data => "256 MiB",
        }
    }

    fn kind_text(self) -> &'static str {
        match self {
            InputKind::Source => "program, robot, cell or test file",
            InputKind::Data => "trace or events file",
        }
    }
}

/// The UTF-8 byte order mark some editors put at the start of a file.
const BOM: &str = "\u{feff}";

/// Reads the text of a user file: at most `kind`'s cap (a larger file, or a device that never
/// ends, is [`FileError::TooLarge`]), without a leading byte order mark, invalid UTF-8 as
/// U+FFFD. `role` names the file in messages ("program", "robot file").
pub fn read_text(path: &Path, role: &'static str, kind: InputKind) -> Result<String, FileError> {
    let shown = || path.display().to_string();
    let unreadable = |err: io::Error| FileError::Unreadable {
        role,
        path: shown(),
        reason: err.to_string(),
    };
    let too_large = || FileError::TooLarge {
        role,
        path: shown(),
        limit: kind.limit_text(),
        kind: kind.kind_text(),
    };
    let meta = fs::metadata(path).map_err(unreadable)?;
    match kind_of(&meta) {
        Kind::Directory => {
            return Err(FileError::Directory {
                role,
                path: shown(),
            });
        }
        // A regular file says its size: refuse a large one without reading it.
        Kind::Regular if meta.len() > kind.limit() => return Err(too_large()),
        _ => {}
    }
    let file = File::open(path).map_err(unreadable)?;
    let mut bytes = Vec::new();
    // One byte more than the cap tells a file of exactly the cap from a longer one.
    file.take(kind.limit() + 1)
        .read_to_end(&mut bytes)
        .map_err(unreadable)?;
    if bytes.len() as u64 > kind.limit() {
        return Err(too_large());
    }
    Ok(text_of(bytes))
}

/// The text of a file's bytes: invalid UTF-8 as U+FFFD, a leading byte order mark dropped.
pub fn text_of(bytes: Vec<u8>) -> String {
    let mut text = match String::from_utf8(bytes) {
        Ok(text) => text,
        Err(err) => String::from_utf8_lossy(err.as_bytes()).into_owned(),
    };
    if text.starts_with(BOM) {
        text.drain(..BOM.len());
    }
    text
}

/// The longest line [`Lines`] reads: 1 MiB, some ten thousand times a monitor command.
pub const LINE_LIMIT: usize = 1024 * 1024;

/// The lines of a stream of commands (the scripted monitor's standard input), read one at a
/// time as they arrive: a line ends at LF, CR LF or a CR alone, as in every file RPL reads; a
/// leading byte order mark is dropped; invalid UTF-8 becomes U+FFFD (the line is still run, and
/// reported where it is wrong). A line longer than [`LINE_LIMIT`] is
/// [`FileError::LineTooLong`] and ends the stream, so `rpl repl < /dev/zero` stops at once
/// instead of filling the memory.
pub struct Lines<R> {
    reader: R,
    role: &'static str,
    name: String,
    read: usize,
    done: bool,
}

impl<R: io::BufRead> Lines<R> {
    /// The lines of `reader`, named `role` on `name` in errors ("monitor script", "standard
    /// input").
    pub fn new(reader: R, role: &'static str, name: impl Into<String>) -> Self {
        Lines {
            reader,
            role,
            name: name.into(),
            read: 0,
            done: false,
        }
    }

    fn unreadable(&self, err: &io::Error) -> FileError {
        FileError::Unreadable {
            role: self.role,
            path: self.name.clone(),
            reason: err.to_string(),
        }
    }

    /// The bytes of the next line without its break; `None` at the end.
    fn next_bytes(&mut self) -> Result<Option<Vec<u8>>, FileError> {
        let mut bytes = Vec::new();
        loop {
            let buffer = match self.reader.fill_buf() {
                Ok(buffer) => buffer,
                Err(err) if err.kind() == io::ErrorKind::Interrupted => continue,
                Err(err) => return Err(self.unreadable(&err)),
            };
            if buffer.is_empty() {
                // The end: the last line needs no break after it.
                return Ok((!bytes.is_empty()).then_some(bytes));
            }
            let Some(at) = buffer.iter().position(|&b| b == b'\n' || b == b'\r') else {
                let taken = buffer.len();
                bytes.extend_from_slice(buffer);
                self.reader.consume(taken);
                if bytes.len() > LINE_LIMIT {
                    return Err(FileError::LineTooLong {
                        role: self.role,
                        path: self.name.clone(),
                        line: self.read + 1,
                        limit: "1 MiB",
                    });
                }
                continue;
            };
            let carriage_return = buffer[at] == b'\r';
            bytes.extend_from_slice(&buffer[..at]);
            self.reader.consume(at + 1);
            if carriage_return {
                // CR LF is one break: look at the next byte (waiting for it if need be).
                loop {
                    match self.reader.fill_buf() {
                        Ok(next) => {
                            if next.first() == Some(&b'\n') {
                                self.reader.consume(1);
                            }
                            break;
                        }
                        Err(err) if err.kind() == io::ErrorKind::Interrupted => continue,
                        // The line is complete; the error shows at the next read.
                        Err(_) => break,
                    }
                }
            }
            if bytes.len() > LINE_LIMIT {
                return Err(FileError::LineTooLong {
                    role: self.role,
                    path: self.name.clone(),
                    line: self.read + 1,
                    limit: "1 MiB",
                });
            }
            return Ok(Some(bytes));
        }
    }
}

impl<R: io::BufRead> Iterator for Lines<R> {
    type Item = Result<String, FileError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.next_bytes() {
            Ok(Some(bytes)) => {
                self.read += 1;
                Some(Ok(if self.read == 1 {
                    text_of(bytes)
                } else {
                    match String::from_utf8(bytes) {
                        Ok(text) => text,
                        Err(err) => String::from_utf8_lossy(err.as_bytes()).into_owned(),
                    }
                }))
            }
            Ok(None) => {
                self.done = true;
                None
            }
            Err(err) => {
                self.done = true;
                Some(Err(err))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("rpl-input-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_byte_order_mark_is_dropped_and_bad_bytes_become_replacement_characters() {
        assert_eq!(
            text_of(b"\xef\xbb\xbf.PROGRAM a()".to_vec()),
            ".PROGRAM a()"
        );
        assert_eq!(text_of(b"a\xffb".to_vec()), "a\u{fffd}b");
        // Only at the start.
        assert_eq!(text_of("x\u{feff}".as_bytes().to_vec()), "x\u{feff}");
    }

    #[test]
    fn a_file_over_the_cap_is_refused_without_being_read_and_one_at_the_cap_is_read() {
        let dir = scratch("cap");
        let at_cap = dir.join("at.rpl");
        let file = File::create(&at_cap).unwrap();
        // Sparse files: no disk space is used.
        file.set_len(SOURCE_LIMIT).unwrap();
        assert_eq!(
            read_text(&at_cap, "program", InputKind::Source)
                .unwrap()
                .len(),
            SOURCE_LIMIT as usize
        );
        let over = dir.join("over.rpl");
        File::create(&over)
            .unwrap()
            .set_len(SOURCE_LIMIT + 1)
            .unwrap();
        let err = read_text(&over, "program", InputKind::Source).unwrap_err();
        assert!(matches!(err, FileError::TooLarge { .. }), "{err:?}");
        assert!(err.to_string().contains("16 MiB"), "{err}");
        let _ = fs::remove_dir_all(&dir);
    }

    /// A device that never ends is read up to the cap, not forever.
    #[cfg(target_os = "linux")]
    #[test]
    fn an_endless_device_stops_at_the_cap() {
        let err = read_text(Path::new("/dev/zero"), "program", InputKind::Source).unwrap_err();
        assert!(matches!(err, FileError::TooLarge { .. }), "{err:?}");
    }

    fn lines_of(bytes: &[u8]) -> Vec<Result<String, FileError>> {
        Lines::new(bytes, "monitor script", "standard input").collect()
    }

    /// LF, CR LF and a CR alone each end one line (`\r\r\n` is two); the last line needs no
    /// break; a byte order mark at the very start is dropped; bad bytes become U+FFFD and the
    /// lines after them are still read.
    #[test]
    fn lines_end_at_every_kind_of_break() {
        let got: Vec<String> = lines_of(b"\xef\xbb\xbfa\nb\r\nc\rd\r\r\ne\xff\n\nf")
            .into_iter()
            .map(Result::unwrap)
            .collect();
        assert_eq!(got, ["a", "b", "c", "d", "", "e\u{fffd}", "", "f"]);
        assert!(lines_of(b"").is_empty());
        assert_eq!(lines_of(b"x\n").len(), 1);
        // A byte order mark later on is text.
        assert_eq!(
            lines_of("a\n\u{feff}b".as_bytes())[1],
            Ok("\u{feff}b".to_string())
        );
    }

    /// A CR LF split across two reads of the stream is still one break.
    #[test]
    fn a_break_split_between_reads_is_one_break() {
        let reader = io::BufReader::with_capacity(2, &b"ab\r\ncd"[..]);
        let got: Vec<String> = Lines::new(reader, "monitor script", "standard input")
            .map(Result::unwrap)
            .collect();
        assert_eq!(got, ["ab", "cd"]);
    }

    /// A line over the limit ends the stream with its line number, having read little more
    /// than the limit: an endless device stops at once.
    #[test]
    fn a_line_over_the_limit_ends_the_stream() {
        let mut input = b"ok\n".to_vec();
        input.extend(std::iter::repeat_n(b'x', LINE_LIMIT + 1));
        input.extend(b"\nnever\n");
        let got = lines_of(&input);
        assert_eq!(got.len(), 2, "the stream ends after the error");
        assert_eq!(got[0], Ok("ok".to_string()));
        assert!(
            matches!(got[1], Err(FileError::LineTooLong { line: 2, .. })),
            "{:?}",
            got[1]
        );
        let exact = [vec![b'y'; LINE_LIMIT], b"\n".to_vec()].concat();
        assert_eq!(
            lines_of(&exact)[0].as_ref().map(String::len),
            Ok(LINE_LIMIT)
        );
        #[cfg(target_os = "linux")]
        {
            let zero = io::BufReader::new(File::open("/dev/zero").unwrap());
            let first = Lines::new(zero, "monitor script", "/dev/zero").next();
            assert!(matches!(
                first,
                Some(Err(FileError::LineTooLong { line: 1, .. }))
            ));
        }
    }

    #[test]
    fn a_directory_is_not_read() {
        let dir = scratch("dir");
        let err = read_text(&dir, "robot file", InputKind::Source).unwrap_err();
        assert!(matches!(err, FileError::Directory { .. }), "{err:?}");
        let _ = fs::remove_dir_all(&dir);
    }
}
