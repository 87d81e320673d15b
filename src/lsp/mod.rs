//! `rpl lsp`: the language server (Language Server Protocol over stdio) for `.rpl`, `.v2` and
//! `.pg` modules.
//!
//! One process, one thread for the analysis, answers from the same front end, checks and
//! formatter the command line uses. Every module's text is parsed and indexed once per edit
//! (`workspace`: [`workspace::Analysis`]); requests read that analysis, so hover and completion
//! cost a lookup. Diagnostics are published a debounce delay after the last change.
//!
//! - `transport`: framing, tolerant of malformed messages; `server`: lifecycle, documents,
//!   diagnostics, settings and the dry run; `handlers`: one handler per request;
//! - `text`: positions (UTF-8 or UTF-16) and URIs; `index`: what one module defines and uses;
//!   `symbols`: what is under the cursor and where a symbol occurs;
//! - the features: `diagnostics`, `hover`, `navigation` (definition, references, rename,
//!   symbols), `completion` (and signature help), `formatting`, `tokens` (semantic tokens);
//! - `settings` (robot, cell, dry run) and `dry_run` (the boundary to `rpl check`'s dry run).
//!
//! Only this module knows LSP and JSON-RPC; the language layers below it know nothing of
//! editors.

pub mod completion;
pub mod diagnostics;
pub mod dry_run;
mod handlers;
pub mod hover;
pub mod incremental;
pub mod index;
pub mod navigation;
mod server;
pub mod settings;
mod shift;
pub mod symbols;
#[cfg(test)]
mod tests;
pub mod text;
pub mod tokens;
pub mod transport;
pub mod workspace;

pub mod formatting;

use std::io::{Read, Write};
use std::sync::mpsc::RecvTimeoutError;
use std::time::Instant;

pub use handlers::DRY_RUN_COMMAND;
pub use server::{DEBOUNCE, Output, Server, codes};

/// Runs the server over `input` and `output` until `exit` or the end of the input; returns
/// the exit status (0 after `shutdown` then `exit`, 1 otherwise).
pub fn serve(input: impl Read + Send + 'static, output: impl Write, mut server: Server) -> i32 {
    let incoming = transport::spawn_reader(input);
    let mut output = std::io::BufWriter::new(output);
    loop {
        let next = match server.next_deadline() {
            Some(deadline) => {
                let wait = deadline.saturating_duration_since(Instant::now());
                incoming.recv_timeout(wait)
            }
            None => incoming.recv().map_err(|_| RecvTimeoutError::Disconnected),
        };
        match next {
            Ok(message) => server.handle(message, Instant::now()),
            Err(RecvTimeoutError::Timeout) => {}
            // The client went away without `exit`.
            Err(RecvTimeoutError::Disconnected) => return 1,
        }
        server.flush(Instant::now());
        for out in server.take_output() {
            let written = match out {
                Output::Message(message) => transport::write_message(&mut output, &message),
                Output::Error { id, code, message } => {
                    transport::write_error(&mut output, id, code, &message)
                }
            };
            if written.is_err() {
                // The client closed our output: nobody is listening any more.
                return 1;
            }
        }
        if let Some(code) = server.exit_code() {
            return code;
        }
    }
}

/// `rpl lsp`: serves on stdin and stdout, dry-running through `rpl check`'s dry run.
pub fn serve_stdio() -> i32 {
    let server = Server::new(Box::new(dry_run::CheckDryRun));
    serve(std::io::stdin(), std::io::stdout().lock(), server)
}
