//! The server as a state machine without I/O: [`Server::handle`] takes one incoming message
//! and the time, [`Server::flush`] publishes the diagnostics that are due, and
//! [`Server::take_output`] hands over what to write. `serve` (in `mod.rs`) connects it to a
//! byte stream; the tests and the benchmark drive it directly or over stdio.
//!
//! Lifecycle as the protocol asks: requests before `initialize` get `ServerNotInitialized`,
//! requests after `shutdown` get `InvalidRequest`, `exit` ends the loop (status 0 after
//! `shutdown`, 1 without). Unknown requests get `MethodNotFound`, unknown notifications are
//! ignored, and a handler that panics answers `InternalError` without ending the server.

use std::collections::{BTreeMap, HashMap};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::time::{Duration, Instant};

use lsp_server::{Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{
    DidChangeConfiguration, DidChangeTextDocument, DidChangeWatchedFiles, DidCloseTextDocument,
    DidOpenTextDocument, DidSaveTextDocument, Notification as _, PublishDiagnostics, ShowMessage,
};
use lsp_types::{Diagnostic, MessageType, PublishDiagnosticsParams, ShowMessageParams, Uri};

use super::diagnostics::{Converter, cap};
use super::dry_run::{DryRun, DryRunModule, DryRunRequest};
use super::settings::{Settings, cell_for, load_settings_robot};
use super::text::{Encoding, apply_edit};
use super::transport::Incoming;
use super::workspace::{Analysis, Workspace};
use crate::robot::Robot;

/// How long after the last change diagnostics are published.
pub const DEBOUNCE: Duration = Duration::from_millis(120);

/// JSON-RPC and LSP error codes the server answers with.
pub mod codes {
    /// The request is not a valid request (or came after `shutdown`).
    pub const INVALID_REQUEST: i32 = -32600;
    /// No such method.
    pub const METHOD_NOT_FOUND: i32 = -32601;
    /// The parameters do not fit the method.
    pub const INVALID_PARAMS: i32 = -32602;
    /// The handler failed.
    pub const INTERNAL_ERROR: i32 = -32603;
    /// A request before `initialize`.
    pub const SERVER_NOT_INITIALIZED: i32 = -32002;
    /// The request was valid but could not be done (rename to a clashing name, ...).
    pub const REQUEST_FAILED: i32 = -32803;
}

/// Something to write to the client.
#[derive(Debug)]
pub enum Output {
    /// A message.
    Message(Message),
    /// An error answer to something whose id could not be read (`"id": null` or its raw id).
    Error {
        /// The raw id, when there was one.
        id: Option<serde_json::Value>,
        /// The error code.
        code: i32,
        /// Why.
        message: String,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Uninitialized,
    Running,
    ShutDown,
}

/// The language server.
pub struct Server {
    pub(super) workspace: Workspace,
    pub(super) encoding: Encoding,
    pub(super) settings: Settings,
    robot: Option<Result<Arc<Robot>, String>>,
    pub(super) dry_run: Box<dyn DryRun>,
    /// The dry run's diagnostics, by URI, published with the others.
    pub(super) dry_run_diagnostics: HashMap<String, Vec<Diagnostic>>,
    told_dry_run_unavailable: bool,
    /// Diagnostics due, by URI: when.
    pending: BTreeMap<String, (Uri, Instant)>,
    /// What was last published, by URI (nothing is sent again unchanged).
    published: HashMap<String, Vec<Diagnostic>>,
    /// The exports generation of the last publication.
    published_generation: u64,
    debounce: Duration,
    state: State,
    exit: Option<i32>,
    output: Vec<Output>,
    next_request: i32,
    pub(super) watch_files: bool,
}

impl Server {
    /// A server that dry-runs through `dry_run`.
    pub fn new(dry_run: Box<dyn DryRun>) -> Self {
        Server {
            workspace: Workspace::default(),
            encoding: Encoding::Utf16,
            settings: Settings::default(),
            robot: None,
            dry_run,
            dry_run_diagnostics: HashMap::new(),
            told_dry_run_unavailable: false,
            pending: BTreeMap::new(),
            published: HashMap::new(),
            published_generation: u64::MAX,
            debounce: DEBOUNCE,
            state: State::Uninitialized,
            exit: None,
            output: Vec::new(),
            next_request: 1,
            watch_files: false,
        }
    }

    /// Changes the debounce delay (the benchmark publishes at once).
    pub fn set_debounce(&mut self, debounce: Duration) {
        self.debounce = debounce;
    }

    /// The exit status once `exit` was received.
    pub fn exit_code(&self) -> Option<i32> {
        self.exit
    }

    /// When diagnostics are next due.
    pub fn next_deadline(&self) -> Option<Instant> {
        self.pending.values().map(|(_, at)| *at).min()
    }

    /// What to write, in order.
    pub fn take_output(&mut self) -> Vec<Output> {
        std::mem::take(&mut self.output)
    }

    pub(super) fn send(&mut self, message: impl Into<Message>) {
        self.output.push(Output::Message(message.into()));
    }

    pub(super) fn notify<N: lsp_types::notification::Notification>(&mut self, params: N::Params) {
        self.send(Notification::new(N::METHOD.to_string(), params));
    }

    pub(super) fn request<R: lsp_types::request::Request>(&mut self, params: R::Params) {
        let id = RequestId::from(self.next_request);
        self.next_request += 1;
        self.send(Request::new(id, R::METHOD.to_string(), params));
    }

    /// Shows a message in the editor.
    pub(super) fn show(&mut self, typ: MessageType, message: String) {
        self.notify::<ShowMessage>(ShowMessageParams { typ, message });
    }

    /// Handles one incoming message at time `now`.
    pub fn handle(&mut self, incoming: Incoming, now: Instant) {
        match incoming {
            Incoming::Invalid { code, id, message } => {
                self.output.push(Output::Error { id, code, message })
            }
            Incoming::Message(Message::Request(request)) => self.request_arrived(request),
            Incoming::Message(Message::Notification(notification)) => {
                self.notification_arrived(notification, now)
            }
            // The client's answers to registerCapability and showMessage: nothing to do.
            Incoming::Message(Message::Response(_)) => {}
        }
    }

    fn request_arrived(&mut self, request: Request) {
        let id = request.id.clone();
        let answer = match self.state {
            State::Uninitialized if request.method != "initialize" => Err((
                codes::SERVER_NOT_INITIALIZED,
                format!("`{}` before `initialize`", request.method),
            )),
            State::Uninitialized => {
                let answer = self.initialize(request);
                if answer.is_ok() {
                    self.state = State::Running;
                }
                answer
            }
            State::ShutDown => Err((
                codes::INVALID_REQUEST,
                format!("`{}` after `shutdown`", request.method),
            )),
            State::Running if request.method == "shutdown" => {
                self.state = State::ShutDown;
                Ok(serde_json::Value::Null)
            }
            State::Running => {
                let method = request.method.clone();
                match catch_unwind(AssertUnwindSafe(|| self.dispatch(request))) {
                    Ok(answer) => answer,
                    Err(_) => Err((
                        codes::INTERNAL_ERROR,
                        format!(
                            "the server failed while answering `{method}` (a bug: please report it)"
                        ),
                    )),
                }
            }
        };
        let response = match answer {
            Ok(result) => Response::new_ok(id, result),
            Err((code, message)) => Response::new_err(id, code, message),
        };
        self.send(response);
    }

    fn notification_arrived(&mut self, notification: Notification, now: Instant) {
        if notification.method == "exit" {
            self.exit = Some(if self.state == State::ShutDown { 0 } else { 1 });
            return;
        }
        if self.state != State::Running {
            return;
        }
        let method = notification.method.clone();
        let outcome = catch_unwind(AssertUnwindSafe(|| self.on_notification(notification, now)));
        match outcome {
            Ok(Ok(())) => {}
            Ok(Err(message)) => {
                self.show(MessageType::WARNING, format!("rpl: {method}: {message}"))
            }
            Err(_) => self.show(
                MessageType::ERROR,
                format!(
                    "rpl: the server failed while handling `{method}` (a bug: please report it)"
                ),
            ),
        }
    }

    fn on_notification(&mut self, notification: Notification, now: Instant) -> Result<(), String> {
        fn params<N: lsp_types::notification::Notification>(
            notification: Notification,
        ) -> Result<N::Params, String> {
            serde_json::from_value(notification.params)
                .map_err(|err| format!("bad parameters: {err}"))
        }
        match notification.method.as_str() {
            "initialized" => {
                self.workspace.scan();
                self.register_watchers();
            }
            DidOpenTextDocument::METHOD => {
                let params = params::<DidOpenTextDocument>(notification)?;
                let document = params.text_document;
                self.workspace
                    .open(document.uri.clone(), document.text, document.version);
                self.schedule(&document.uri, now);
                if self.settings.dry_run {
                    self.dry_run_first_program(&document.uri);
                }
            }
            DidChangeTextDocument::METHOD => {
                let params = params::<DidChangeTextDocument>(notification)?;
                let uri = params.text_document.uri;
                let encoding = self.encoding;
                let version = params.text_document.version;
                let mut changes = params.content_changes;
                let changed = match changes.as_slice() {
                    // One edit (typing): the incremental path where it applies.
                    [change] if change.range.is_some() => {
                        let change = changes.remove(0);
                        let range = change.range.unwrap_or_default();
                        self.workspace
                            .edit_range(&uri, version, range, encoding, &change.text)
                    }
                    _ => self.workspace.edit(&uri, version, |text| {
                        for change in changes {
                            match change.range {
                                Some(range) => {
                                    let lines = super::text::LineIndex::new(text);
                                    let span = lines.span(text, range, encoding);
                                    apply_edit(text, span, &change.text);
                                }
                                None => *text = change.text,
                            }
                        }
                    }),
                };
                if !changed {
                    return Err(format!("`{}` is not open", uri.as_str()));
                }
                self.dry_run_diagnostics.remove(uri.as_str());
                self.schedule(&uri, now + self.debounce);
            }
            DidSaveTextDocument::METHOD => {
                let params = params::<DidSaveTextDocument>(notification)?;
                if self.settings.dry_run {
                    self.dry_run_first_program(&params.text_document.uri);
                }
            }
            DidCloseTextDocument::METHOD => {
                let params = params::<DidCloseTextDocument>(notification)?;
                let uri = params.text_document.uri;
                self.workspace.close(&uri);
                self.pending.remove(uri.as_str());
                self.dry_run_diagnostics.remove(uri.as_str());
                if self.published.remove(uri.as_str()).is_some() {
                    self.publish(uri, Vec::new());
                }
                self.schedule_open(now);
            }
            DidChangeConfiguration::METHOD => {
                let params = params::<DidChangeConfiguration>(notification)?;
                self.apply_settings(&params.settings);
            }
            DidChangeWatchedFiles::METHOD => {
                let params = params::<DidChangeWatchedFiles>(notification)?;
                for change in params.changes {
                    self.workspace.file_changed(&change.uri);
                }
                self.schedule_open(now);
            }
            // `$/cancelRequest`, `$/setTrace` and anything else: nothing to do (requests are
            // answered in order, each at once).
            _ => {}
        }
        Ok(())
    }

    /// Diagnostics of `uri` are due at `at` (a later change moves them later).
    fn schedule(&mut self, uri: &Uri, at: Instant) {
        self.pending
            .insert(uri.as_str().to_string(), (uri.clone(), at));
    }

    /// Every open document is due at `now` (something they may depend on changed).
    fn schedule_open(&mut self, now: Instant) {
        for uri in self.workspace.open_uris() {
            self.pending
                .entry(uri.as_str().to_string())
                .or_insert((uri, now));
        }
    }

    /// Publishes the diagnostics due by `now`, and those of other open documents whose static
    /// checks a change of exports made out of date.
    pub fn flush(&mut self, now: Instant) {
        let due: Vec<Uri> = self
            .pending
            .values()
            .filter(|(_, at)| *at <= now)
            .map(|(uri, _)| uri.clone())
            .collect();
        if due.is_empty() {
            return;
        }
        for uri in &due {
            self.pending.remove(uri.as_str());
            self.publish_current(uri);
        }
        if self.workspace.generation() != self.published_generation {
            // The set of programs or globals changed: every open document's checks may have.
            for uri in self.workspace.open_uris() {
                if !due.contains(&uri) && !self.pending.contains_key(uri.as_str()) {
                    self.publish_current(&uri);
                }
            }
            self.published_generation = self.workspace.generation();
        }
    }

    /// The diagnostics of one document now.
    pub fn diagnostics(&mut self, uri: &Uri) -> Vec<Diagnostic> {
        let Some(analysis) = self.workspace.analysis(uri) else {
            return Vec::new();
        };
        let checks = self.workspace.checks(uri);
        let converter = Converter {
            uri,
            text: &analysis.text,
            lines: &analysis.lines,
            encoding: self.encoding,
        };
        let mut diagnostics: Vec<Diagnostic> = analysis
            .parse
            .diagnostics
            .iter()
            .map(|error| converter.syntax(error))
            .chain(checks.iter().map(|check| converter.check(check)))
            .collect();
        if let Some(dry_run) = self.dry_run_diagnostics.get(uri.as_str()) {
            diagnostics.extend(dry_run.iter().cloned());
        }
        // In source order, whatever found them (stable: syntax before checks at one place).
        diagnostics.sort_by_key(|d| (d.range.start.line, d.range.start.character));
        cap(diagnostics)
    }

    fn publish_current(&mut self, uri: &Uri) {
        if !self.workspace.get(uri).is_some_and(|doc| doc.open) {
            return;
        }
        let diagnostics = self.diagnostics(uri);
        if self.published.get(uri.as_str()) == Some(&diagnostics) {
            return;
        }
        self.published
            .insert(uri.as_str().to_string(), diagnostics.clone());
        self.publish(uri.clone(), diagnostics);
    }

    fn publish(&mut self, uri: Uri, diagnostics: Vec<Diagnostic>) {
        let version = self.workspace.get(&uri).and_then(|doc| doc.version);
        self.notify::<PublishDiagnostics>(PublishDiagnosticsParams {
            uri,
            diagnostics,
            version,
        });
    }

    /// Applies settings from the client.
    pub(super) fn apply_settings(&mut self, value: &serde_json::Value) {
        match Settings::from_json(value) {
            Ok(settings) => {
                if settings.robot != self.settings.robot {
                    self.robot = None;
                }
                self.settings = settings;
                if let Err(message) = self.robot_now() {
                    self.show(MessageType::ERROR, format!("rpl: {message}"));
                }
            }
            Err(message) => self.show(MessageType::ERROR, message),
        }
    }

    /// The robot of the settings, loaded once per setting.
    fn robot_now(&mut self) -> Result<Arc<Robot>, String> {
        if self.robot.is_none() {
            let root = self.workspace.roots.first().cloned();
            self.robot = Some(load_settings_robot(&self.settings, root.as_deref()).map(Arc::new));
        }
        self.robot
            .clone()
            .unwrap_or_else(|| Err("no robot".to_string()))
    }

    /// The robot, when it loads.
    pub(super) fn robot(&mut self) -> Option<Arc<Robot>> {
        self.robot_now().ok()
    }

    fn register_watchers(&mut self) {
        if !self.watch_files {
            return;
        }
        use lsp_types::{
            DidChangeWatchedFilesRegistrationOptions, FileSystemWatcher, GlobPattern, Registration,
            RegistrationParams,
        };
        let watchers = super::workspace::EXTENSIONS
            .iter()
            .map(|ext| FileSystemWatcher {
                glob_pattern: GlobPattern::String(format!("**/*.{ext}")),
                kind: None,
            })
            .collect();
        let options = DidChangeWatchedFilesRegistrationOptions { watchers };
        self.request::<lsp_types::request::RegisterCapability>(RegistrationParams {
            registrations: vec![Registration {
                id: "rpl-module-files".to_string(),
                method: DidChangeWatchedFiles::METHOD.to_string(),
                register_options: serde_json::to_value(options).ok(),
            }],
        });
    }

    fn dry_run_first_program(&mut self, uri: &Uri) {
        let Some(analysis) = self.workspace.analysis(uri) else {
            return;
        };
        if let Some(program) = analysis.index.programs.first() {
            let name = program.name.text.clone();
            let _ = self.dry_run(uri, &name);
        }
    }

    /// Dry-runs `program` of `uri` with the workspace's robot and cell; its problems become
    /// diagnostics. `Err` when no dry run could be made, with the reason (shown once).
    pub(super) fn dry_run(&mut self, uri: &Uri, program: &str) -> Result<usize, String> {
        let Some(doc) = self.workspace.get(uri) else {
            return Err(format!(
                "`{}` is not a module of the workspace",
                uri.as_str()
            ));
        };
        let first = DryRunModule {
            path: doc.path.clone(),
            name: doc.name(),
            source: doc.text.clone(),
        };
        let mut modules = vec![first];
        let mut uris = vec![uri.clone()];
        for other in self.workspace.documents() {
            if other.uri != *uri {
                modules.push(DryRunModule {
                    path: other.path.clone(),
                    name: other.name(),
                    source: other.text.clone(),
                });
                uris.push(other.uri.clone());
            }
        }
        let root = self.workspace.roots.first().cloned();
        let request = DryRunRequest {
            program: program.to_string(),
            robot: super::settings::resolve_path(&self.settings.robot, root.as_deref()),
            cell: cell_for(modules[0].path.as_deref(), &self.settings, root.as_deref()),
            modules,
        };
        match self.dry_run.run(&request) {
            Ok(problems) => {
                let mut by_uri: HashMap<String, Vec<Diagnostic>> = HashMap::new();
                for problem in &problems {
                    let Some(problem_uri) = uris.get(problem.module) else {
                        continue;
                    };
                    let Some(analysis) = self.workspace.analysis(problem_uri) else {
                        continue;
                    };
                    let converter = Converter {
                        uri: problem_uri,
                        text: &analysis.text,
                        lines: &analysis.lines,
                        encoding: self.encoding,
                    };
                    by_uri
                        .entry(problem_uri.as_str().to_string())
                        .or_default()
                        .push(converter.dry_run(problem));
                }
                for uri in &uris {
                    self.dry_run_diagnostics.remove(uri.as_str());
                }
                self.dry_run_diagnostics.extend(by_uri);
                for uri in uris {
                    self.publish_current(&uri);
                }
                Ok(problems.len())
            }
            Err(reason) => {
                if !self.told_dry_run_unavailable {
                    self.told_dry_run_unavailable = true;
                    self.show(MessageType::WARNING, format!("rpl: {reason}"));
                }
                Err(reason)
            }
        }
    }

    /// Every module's analysis, in URI order.
    pub(super) fn modules(&mut self) -> Vec<(Uri, Arc<Analysis>)> {
        self.workspace.all_analyses()
    }
}
