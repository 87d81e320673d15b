//! The requests: `initialize` (capabilities, position encoding, workspace folders, settings)
//! and one handler per feature, each turning LSP positions into byte offsets of the front end
//! and the answer back.

use lsp_server::Request;
use lsp_types::request::{
    CodeActionRequest, Completion, DocumentSymbolRequest, ExecuteCommand, Formatting,
    GotoDefinition, HoverRequest, PrepareRenameRequest, RangeFormatting, References, Rename,
    Request as _, SemanticTokensFullRequest, SignatureHelpRequest, WorkspaceSymbolRequest,
};
use lsp_types::{
    CodeAction, CodeActionOrCommand, CodeActionProviderCapability, Command, CompletionOptions,
    CompletionResponse, ExecuteCommandOptions, GotoDefinitionResponse, Hover, HoverContents,
    HoverProviderCapability, InitializeParams, InitializeResult, MarkupContent, MarkupKind, OneOf,
    PositionEncodingKind, PrepareRenameResponse, RenameOptions, SaveOptions, SemanticTokens,
    SemanticTokensFullOptions, SemanticTokensOptions, SemanticTokensResult,
    SemanticTokensServerCapabilities, ServerCapabilities, ServerInfo, SignatureHelpOptions,
    TextDocumentSyncCapability, TextDocumentSyncKind, TextDocumentSyncOptions,
    TextDocumentSyncSaveOptions, Uri, WorkDoneProgressOptions,
};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::server::{Server, codes};
use super::text::{Encoding, uri_to_path};
use super::{completion, formatting, hover, navigation, tokens};

/// The command of the code action "dry-run this program": arguments `[uri, program]`.
pub const DRY_RUN_COMMAND: &str = "rpl.dryRun";

/// A handler's answer: the result, or an error code and message.
pub(super) type Answer = Result<Value, (i32, String)>;

fn params<P: DeserializeOwned>(request: Request) -> Result<P, (i32, String)> {
    serde_json::from_value(request.params).map_err(|err| {
        (
            codes::INVALID_PARAMS,
            format!("bad parameters for `{}`: {err}", request.method),
        )
    })
}

fn ok(value: impl Serialize) -> Answer {
    serde_json::to_value(value).map_err(|err| (codes::INTERNAL_ERROR, err.to_string()))
}

impl Server {
    pub(super) fn initialize(&mut self, request: Request) -> Answer {
        let params: InitializeParams = params(request)?;
        let offered = params
            .capabilities
            .general
            .as_ref()
            .and_then(|general| general.position_encodings.as_ref());
        self.encoding = match offered {
            Some(kinds) if kinds.contains(&PositionEncodingKind::UTF8) => Encoding::Utf8,
            _ => Encoding::Utf16,
        };
        self.watch_files = params
            .capabilities
            .workspace
            .as_ref()
            .and_then(|workspace| workspace.did_change_watched_files.as_ref())
            .and_then(|watch| watch.dynamic_registration)
            .unwrap_or(false);
        #[allow(deprecated)] // `root_uri` is how older clients name the folder.
        let folders: Vec<Uri> = match (&params.workspace_folders, &params.root_uri) {
            (Some(folders), _) if !folders.is_empty() => {
                folders.iter().map(|folder| folder.uri.clone()).collect()
            }
            (_, Some(root)) => vec![root.clone()],
            _ => Vec::new(),
        };
        self.workspace.roots = folders.iter().filter_map(uri_to_path).collect();
        if let Some(options) = &params.initialization_options {
            self.apply_settings(options);
        }
        let result = InitializeResult {
            capabilities: capabilities(self.encoding),
            server_info: Some(ServerInfo {
                name: "rpl".to_string(),
                version: Some(env!("CARGO_PKG_VERSION").to_string()),
            }),
        };
        ok(result)
    }

    pub(super) fn dispatch(&mut self, request: Request) -> Answer {
        match request.method.as_str() {
            HoverRequest::METHOD => self.hover(params(request)?),
            GotoDefinition::METHOD => self.definition(params(request)?),
            References::METHOD => self.references(params(request)?),
            DocumentSymbolRequest::METHOD => self.document_symbols(params(request)?),
            WorkspaceSymbolRequest::METHOD => self.workspace_symbols(params(request)?),
            Completion::METHOD => self.completion(params(request)?),
            SignatureHelpRequest::METHOD => self.signature_help(params(request)?),
            Formatting::METHOD => self.formatting(params(request)?),
            RangeFormatting::METHOD => self.range_formatting(params(request)?),
            SemanticTokensFullRequest::METHOD => self.semantic_tokens(params(request)?),
            PrepareRenameRequest::METHOD => self.prepare_rename(params(request)?),
            Rename::METHOD => self.rename(params(request)?),
            CodeActionRequest::METHOD => self.code_action(params(request)?),
            ExecuteCommand::METHOD => self.execute_command(params(request)?),
            method => Err((
                codes::METHOD_NOT_FOUND,
                format!("`{method}` is not a method of the rpl language server"),
            )),
        }
    }

    /// The analysis of `uri` and the byte offset of `position`.
    fn at(
        &mut self,
        uri: &Uri,
        position: lsp_types::Position,
    ) -> Result<(std::sync::Arc<super::workspace::Analysis>, usize), (i32, String)> {
        let analysis = self.workspace.analysis(uri).ok_or_else(|| {
            (
                codes::INVALID_PARAMS,
                format!(
                    "`{}` is not open and not a module of the workspace",
                    uri.as_str()
                ),
            )
        })?;
        let offset = analysis
            .lines
            .offset(&analysis.text, position, self.encoding);
        Ok((analysis, offset))
    }

    fn hover(&mut self, params: lsp_types::HoverParams) -> Answer {
        let position = params.text_document_position_params;
        let uri = position.text_document.uri;
        let (analysis, offset) = self.at(&uri, position.position)?;
        let robot = self.robot();
        let modules = self.modules();
        let Some((text, span)) = hover::hover(&modules, &uri, offset, robot.as_deref()) else {
            return Ok(Value::Null);
        };
        ok(Hover {
            contents: HoverContents::Markup(MarkupContent {
                kind: MarkupKind::Markdown,
                value: text,
            }),
            range: Some(analysis.lines.range(&analysis.text, span, self.encoding)),
        })
    }

    fn definition(&mut self, params: lsp_types::GotoDefinitionParams) -> Answer {
        let position = params.text_document_position_params;
        let uri = position.text_document.uri;
        let (_, offset) = self.at(&uri, position.position)?;
        let modules = self.modules();
        let locations = navigation::definition(&modules, &uri, offset, self.encoding);
        if locations.is_empty() {
            return Ok(Value::Null);
        }
        ok(GotoDefinitionResponse::Array(locations))
    }

    fn references(&mut self, params: lsp_types::ReferenceParams) -> Answer {
        let position = params.text_document_position;
        let uri = position.text_document.uri;
        let (_, offset) = self.at(&uri, position.position)?;
        let modules = self.modules();
        ok(navigation::references(
            &modules,
            &uri,
            offset,
            params.context.include_declaration,
            self.encoding,
        ))
    }

    fn document_symbols(&mut self, params: lsp_types::DocumentSymbolParams) -> Answer {
        let uri = params.text_document.uri;
        let (analysis, _) = self.at(&uri, lsp_types::Position::default())?;
        ok(lsp_types::DocumentSymbolResponse::Nested(
            navigation::document_symbols(&analysis, self.encoding),
        ))
    }

    fn workspace_symbols(&mut self, params: lsp_types::WorkspaceSymbolParams) -> Answer {
        let modules = self.modules();
        ok(navigation::workspace_symbols(
            &modules,
            &params.query,
            self.encoding,
        ))
    }

    fn completion(&mut self, params: lsp_types::CompletionParams) -> Answer {
        let position = params.text_document_position;
        let uri = position.text_document.uri;
        let (_, offset) = self.at(&uri, position.position)?;
        let modules = self.modules();
        ok(CompletionResponse::Array(completion::complete(
            &modules, &uri, offset,
        )))
    }

    fn signature_help(&mut self, params: lsp_types::SignatureHelpParams) -> Answer {
        let position = params.text_document_position_params;
        let uri = position.text_document.uri;
        let (_, offset) = self.at(&uri, position.position)?;
        let modules = self.modules();
        ok(completion::signature_help(&modules, &uri, offset))
    }

    fn formatting(&mut self, params: lsp_types::DocumentFormattingParams) -> Answer {
        let uri = params.text_document.uri;
        let (analysis, _) = self.at(&uri, lsp_types::Position::default())?;
        match formatting::format_document(&analysis, self.encoding) {
            Ok(edits) => ok(edits),
            Err(reason) => {
                self.show(lsp_types::MessageType::WARNING, format!("rpl: {reason}"));
                Ok(Value::Null)
            }
        }
    }

    fn range_formatting(&mut self, params: lsp_types::DocumentRangeFormattingParams) -> Answer {
        let uri = params.text_document.uri;
        let (analysis, _) = self.at(&uri, lsp_types::Position::default())?;
        let span = analysis
            .lines
            .span(&analysis.text, params.range, self.encoding);
        match formatting::format_range(&analysis, span, self.encoding) {
            Ok(edits) => ok(edits),
            Err(reason) => {
                self.show(lsp_types::MessageType::WARNING, format!("rpl: {reason}"));
                Ok(Value::Null)
            }
        }
    }

    fn semantic_tokens(&mut self, params: lsp_types::SemanticTokensParams) -> Answer {
        let uri = params.text_document.uri;
        let (analysis, _) = self.at(&uri, lsp_types::Position::default())?;
        ok(SemanticTokensResult::Tokens(SemanticTokens {
            result_id: None,
            data: tokens::semantic_tokens(&analysis, self.encoding),
        }))
    }

    fn prepare_rename(&mut self, params: lsp_types::TextDocumentPositionParams) -> Answer {
        let uri = params.text_document.uri;
        let (analysis, offset) = self.at(&uri, params.position)?;
        let modules = self.modules();
        match navigation::prepare_rename(&modules, &uri, offset) {
            Some((span, placeholder)) => ok(PrepareRenameResponse::RangeWithPlaceholder {
                range: analysis.lines.range(&analysis.text, span, self.encoding),
                placeholder,
            }),
            None => Ok(Value::Null),
        }
    }

    fn rename(&mut self, params: lsp_types::RenameParams) -> Answer {
        let position = params.text_document_position;
        let uri = position.text_document.uri;
        let (_, offset) = self.at(&uri, position.position)?;
        let modules = self.modules();
        match navigation::rename(&modules, &uri, offset, &params.new_name, self.encoding) {
            Ok(edit) => ok(edit),
            Err(reason) => Err((codes::REQUEST_FAILED, reason)),
        }
    }

    fn code_action(&mut self, params: lsp_types::CodeActionParams) -> Answer {
        let uri = params.text_document.uri;
        let (analysis, offset) = self.at(&uri, params.range.start)?;
        let wanted = params.context.only.as_ref();
        let kind = lsp_types::CodeActionKind::new("source.rpl.dryRun");
        if wanted.is_some_and(|only| !only.iter().any(|k| kind.as_str().starts_with(k.as_str()))) {
            return ok(Vec::<CodeActionOrCommand>::new());
        }
        let Some(program) = analysis.index.program_at(offset) else {
            return ok(Vec::<CodeActionOrCommand>::new());
        };
        let title = format!("Dry-run program `{}`", program.name.text);
        let command = Command {
            title: title.clone(),
            command: DRY_RUN_COMMAND.to_string(),
            arguments: Some(vec![
                Value::String(uri.as_str().to_string()),
                Value::String(program.name.text.clone()),
            ]),
        };
        ok(vec![CodeActionOrCommand::CodeAction(CodeAction {
            title,
            kind: Some(kind),
            command: Some(command),
            ..CodeAction::default()
        })])
    }

    fn execute_command(&mut self, params: lsp_types::ExecuteCommandParams) -> Answer {
        if params.command != DRY_RUN_COMMAND {
            return Err((
                codes::INVALID_PARAMS,
                format!("unknown command `{}`", params.command),
            ));
        }
        let (Some(Value::String(uri)), Some(Value::String(program))) =
            (params.arguments.first(), params.arguments.get(1))
        else {
            return Err((
                codes::INVALID_PARAMS,
                format!("`{DRY_RUN_COMMAND}` takes a module URI and a program name"),
            ));
        };
        let uri: Uri = uri
            .parse()
            .map_err(|_| (codes::INVALID_PARAMS, format!("`{uri}` is not a URI")))?;
        match self.dry_run(&uri, program) {
            Ok(problems) => ok(serde_json::json!({ "ran": true, "problems": problems })),
            Err(reason) => ok(serde_json::json!({ "ran": false, "reason": reason })),
        }
    }
}

fn capabilities(encoding: Encoding) -> ServerCapabilities {
    ServerCapabilities {
        position_encoding: Some(match encoding {
            Encoding::Utf8 => PositionEncodingKind::UTF8,
            Encoding::Utf16 => PositionEncodingKind::UTF16,
        }),
        text_document_sync: Some(TextDocumentSyncCapability::Options(
            TextDocumentSyncOptions {
                open_close: Some(true),
                change: Some(TextDocumentSyncKind::INCREMENTAL),
                save: Some(TextDocumentSyncSaveOptions::SaveOptions(SaveOptions {
                    include_text: Some(false),
                })),
                ..TextDocumentSyncOptions::default()
            },
        )),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        workspace_symbol_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec!["$".to_string(), "#".to_string()]),
            ..CompletionOptions::default()
        }),
        signature_help_provider: Some(SignatureHelpOptions {
            trigger_characters: Some(vec!["(".to_string(), ",".to_string()]),
            retrigger_characters: None,
            work_done_progress_options: WorkDoneProgressOptions::default(),
        }),
        document_formatting_provider: Some(OneOf::Left(true)),
        document_range_formatting_provider: Some(OneOf::Left(true)),
        rename_provider: Some(OneOf::Right(RenameOptions {
            prepare_provider: Some(true),
            work_done_progress_options: WorkDoneProgressOptions::default(),
        })),
        semantic_tokens_provider: Some(SemanticTokensServerCapabilities::SemanticTokensOptions(
            SemanticTokensOptions {
                legend: tokens::legend(),
                full: Some(SemanticTokensFullOptions::Bool(true)),
                range: None,
                work_done_progress_options: WorkDoneProgressOptions::default(),
            },
        )),
        code_action_provider: Some(CodeActionProviderCapability::Simple(true)),
        execute_command_provider: Some(ExecuteCommandOptions {
            commands: vec![DRY_RUN_COMMAND.to_string()],
            work_done_progress_options: WorkDoneProgressOptions::default(),
        }),
        ..ServerCapabilities::default()
    }
}
