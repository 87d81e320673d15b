//! `rpl lsp`: the language server, speaking the Language Server Protocol on stdin and stdout
//! (editor set-up in `editors/vscode/README.md` and the README).

use super::Status;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Accepted for editors that pass it (the server always uses stdio)
    #[arg(long)]
    pub stdio: bool,
}

pub fn run(_args: Args) -> Status {
    match crate::lsp::serve_stdio() {
        0 => Status::Success,
        _ => Status::Failed,
    }
}
