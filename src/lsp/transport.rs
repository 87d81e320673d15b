//! JSON-RPC framing over a byte stream (`Content-Length` headers), tolerant of bad input: a
//! body that is not JSON, or JSON that is not a message, becomes [`Incoming::Invalid`] (the
//! server answers it with a JSON-RPC error and reads on), and a garbled header block is
//! skipped up to the next blank line. `lsp_server`'s own reader ends the connection at the
//! first malformed message instead, so the server reads with this one and uses `lsp_server`'s
//! message types.

use std::io::{self, BufRead, Read, Write};
use std::sync::mpsc;

use lsp_server::Message;

/// A message body larger than this is skipped and reported (a 50,000-line module is about
/// 2 MB).
pub const MAX_MESSAGE_BYTES: usize = 64 << 20;

/// What the reader got.
#[derive(Debug)]
pub enum Incoming {
    /// A request, response or notification.
    Message(Message),
    /// Something that is not one: the JSON-RPC error code to answer with, the request id when
    /// one could be read, and why.
    Invalid {
        /// `-32700` (parse error) or `-32600` (invalid request).
        code: i32,
        /// The `id` of the bad request, when it had a readable one.
        id: Option<serde_json::Value>,
        /// What was wrong.
        message: String,
    },
}

const PARSE_ERROR: i32 = -32700;
const INVALID_REQUEST: i32 = -32600;

/// Reads the next message; `Ok(None)` at the end of the stream.
pub fn read_message(input: &mut impl BufRead) -> io::Result<Option<Incoming>> {
    let mut length: Option<usize> = None;
    let mut bad_header: Option<String> = None;
    let mut line = Vec::new();
    let mut saw_header = false;
    loop {
        line.clear();
        // Header lines are short; a "line" without a break for 64 KiB is garbage.
        let read = input.take(64 << 10).read_until(b'\n', &mut line)?;
        if read == 0 {
            return Ok(None);
        }
        let text = String::from_utf8_lossy(&line);
        let text = text.trim_end_matches(['\r', '\n']);
        if text.is_empty() {
            if saw_header {
                break;
            }
            // Blank lines between messages: skip.
            continue;
        }
        saw_header = true;
        match text.split_once(':') {
            Some((name, value)) if name.trim().eq_ignore_ascii_case("Content-Length") => {
                match value.trim().parse::<usize>() {
                    Ok(value) => length = Some(value),
                    Err(_) => bad_header = Some(format!("bad Content-Length `{}`", value.trim())),
                }
            }
            Some(_) => {}
            None => bad_header = Some(format!("malformed header line `{}`", shorten(text))),
        }
    }
    let Some(length) = length else {
        return Ok(Some(Incoming::Invalid {
            code: PARSE_ERROR,
            id: None,
            message: bad_header.unwrap_or_else(|| "no Content-Length header".to_string()),
        }));
    };
    if length > MAX_MESSAGE_BYTES {
        let skipped = io::copy(&mut input.take(length as u64), &mut io::sink())?;
        if skipped < length as u64 {
            return Ok(None);
        }
        return Ok(Some(Incoming::Invalid {
            code: INVALID_REQUEST,
            id: None,
            message: format!("message of {length} bytes is over the limit of {MAX_MESSAGE_BYTES}"),
        }));
    }
    let mut body = vec![0; length];
    if let Err(err) = input.read_exact(&mut body) {
        return if err.kind() == io::ErrorKind::UnexpectedEof {
            Ok(None)
        } else {
            Err(err)
        };
    }
    Ok(Some(decode(&body)))
}

fn shorten(text: &str) -> String {
    text.chars().take(60).collect()
}

fn decode(body: &[u8]) -> Incoming {
    let value: serde_json::Value = match serde_json::from_slice(body) {
        Ok(value) => value,
        Err(err) => {
            return Incoming::Invalid {
                code: PARSE_ERROR,
                id: None,
                message: format!("the message is not JSON: {err}"),
            };
        }
    };
    let id = value.get("id").cloned();
    match serde_json::from_value::<Message>(value) {
        Ok(message) => Incoming::Message(message),
        Err(err) => Incoming::Invalid {
            code: INVALID_REQUEST,
            id,
            message: format!("not a JSON-RPC request, response or notification: {err}"),
        },
    }
}

/// Reads messages on a thread of its own until the stream ends or the receiver is dropped.
pub fn spawn_reader(input: impl Read + Send + 'static) -> mpsc::Receiver<Incoming> {
    let (sender, receiver) = mpsc::channel();
    std::thread::Builder::new()
        .name("rpl-lsp-reader".to_string())
        .spawn(move || {
            let mut input = io::BufReader::with_capacity(1 << 16, input);
            while let Ok(Some(incoming)) = read_message(&mut input) {
                let exit = matches!(&incoming, Incoming::Message(Message::Notification(n)) if n.method == "exit");
                if sender.send(incoming).is_err() || exit {
                    break;
                }
            }
        })
        .map(|_| ())
        .unwrap_or_else(|_| {
            // No thread: the receiver sees the stream end at once.
        });
    receiver
}

/// Writes one message.
pub fn write_message(output: &mut impl Write, message: &Message) -> io::Result<()> {
    message.write(output)
}

/// Writes a JSON-RPC error response whose request id could not be read (`"id": null`).
pub fn write_error(
    output: &mut impl Write,
    id: Option<serde_json::Value>,
    code: i32,
    message: &str,
) -> io::Result<()> {
    let body = serde_json::json!({
        "jsonrpc": "2.0",
        "id": id.unwrap_or(serde_json::Value::Null),
        "error": { "code": code, "message": message },
    })
    .to_string();
    write!(output, "Content-Length: {}\r\n\r\n{body}", body.len())?;
    output.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(body: &str) -> String {
        format!("Content-Length: {}\r\n\r\n{body}", body.len())
    }

    #[test]
    fn bad_bodies_and_headers_are_reported_and_reading_goes_on() {
        let stream = [
            frame("{not json"),
            "Garbage header\r\nContent-Length: 2\r\n\r\n{}".to_string(),
            "X-Other: 1\r\n\r\n".to_string(),
            frame(r#"{"jsonrpc":"2.0","id":7,"params":{}}"#),
            frame(r#"{"jsonrpc":"2.0","method":"initialized","params":{}}"#),
        ]
        .concat();
        let mut input = io::Cursor::new(stream.into_bytes());
        let mut got = Vec::new();
        while let Some(incoming) = read_message(&mut input).unwrap() {
            got.push(incoming);
        }
        assert_eq!(got.len(), 5, "{got:?}");
        assert!(matches!(
            &got[0],
            Incoming::Invalid {
                code: PARSE_ERROR,
                ..
            }
        ));
        // The garbled header line is noted, but the length was read: `{}` is no message.
        assert!(matches!(
            &got[1],
            Incoming::Invalid {
                code: INVALID_REQUEST,
                ..
            }
        ));
        assert!(matches!(
            &got[2],
            Incoming::Invalid {
                code: PARSE_ERROR,
                ..
            }
        ));
        assert!(
            matches!(&got[3], Incoming::Invalid { code: INVALID_REQUEST, id: Some(id), .. } if id == 7)
        );
        assert!(
            matches!(&got[4], Incoming::Message(Message::Notification(n)) if n.method == "initialized")
        );
    }

    #[test]
    fn a_truncated_body_ends_the_stream() {
        let mut input = io::Cursor::new(b"Content-Length: 100\r\n\r\n{\"a\"".to_vec());
        assert!(read_message(&mut input).unwrap().is_none());
    }
}
