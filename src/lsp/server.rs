//! The server loop: LSP messages in, answers and diagnostics out, over one [`Wire`].
//!
//! Single-threaded and synchronous: checking `examples/parking.syn` with its libraries
//! and publishing the result takes well under a millisecond even in a debug build, so
//! every change is checked at once (with every other open document, since any of them
//! may import the changed one) and every request answered from the latest check. Each handler runs under `catch_unwind`: a bug in a handler
//! answers that one request with an error (or drops that one notification) instead of
//! taking the editor's server down. After `shutdown` every request is refused; `exit`
//! ends the loop, successfully only if `shutdown` came first, as the protocol asks.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};

use lsp_server::{ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _,
    PublishDiagnostics,
};
use lsp_types::request::{
    Completion, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest, Request as _,
};
use lsp_types::{
    CompletionOptions, CompletionResponse, DocumentFormattingParams, DocumentSymbolParams,
    GotoDefinitionParams, GotoDefinitionResponse, HoverParams, InitializeParams, OneOf,
    PublishDiagnosticsParams, ServerCapabilities, ServerInfo, TextDocumentPositionParams,
    TextDocumentSyncCapability, TextDocumentSyncKind, Uri,
};
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::client::ClientSupport;
use super::document::Document;
use super::overlay::Overlay;
use super::position::TextLines;
use super::stdlib_files::StdlibFiles;
use super::wire::Wire;
use super::{completion, definition, diagnostics, formatting, hover, locations, symbols};
use crate::load::FsResolver;

/// How the session ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// `shutdown` then `exit`: the orderly way.
    Orderly,
    /// `exit` without `shutdown`, or the client went away.
    Abruptly,
}

pub fn capabilities() -> ServerCapabilities {
    ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(lsp_types::HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec!["?".to_string()]),
            ..CompletionOptions::default()
        }),
        document_symbol_provider: Some(OneOf::Left(true)),
        document_formatting_provider: Some(OneOf::Left(true)),
        ..ServerCapabilities::default()
    }
}

/// Runs the initialisation handshake and then the session on `wire`.
pub fn serve(mut wire: Wire<'_>, resolver: FsResolver) -> Result<Ended, String> {
    let (id, params) = initialize_request(&mut wire)
        .map_err(|e| format!("the client did not initialise the session: {e}"))?;
    // A client sending capabilities we cannot read still gets a working server, with
    // the plainest choices.
    let client = serde_json::from_value::<InitializeParams>(params)
        .map(|p| ClientSupport::from_capabilities(&p.capabilities))
        .unwrap_or_default();
    let result = serde_json::json!({
        "capabilities": capabilities(),
        "serverInfo": ServerInfo {
            name: "synapse".to_string(),
            version: Some(env!("CARGO_PKG_VERSION").to_string()),
        },
    });
    // Answered directly rather than through `initialize_finish`, which would insist
    // that the next message be `initialized`: a client that skips it still gets
    // answers, and `initialized` itself is ignored like any notification we do not need.
    wire.send(Response::new_ok(id, result))?;
    let mut server = Server {
        wire,
        resolver,
        client,
        documents: HashMap::new(),
        stdlib: StdlibFiles::default(),
        shutting_down: false,
    };
    server.run()
}

/// Waits for `initialize`. Requests before it are refused as the protocol asks, other
/// notifications and responses are ignored; `exit` or the end of input ends the wait.
fn initialize_request(wire: &mut Wire<'_>) -> Result<(RequestId, Value), String> {
    loop {
        match wire.receive()? {
            Some(Message::Request(r)) if r.method == "initialize" => return Ok((r.id, r.params)),
            Some(Message::Request(r)) => wire.send(Response::new_err(
                r.id,
                ErrorCode::ServerNotInitialized as i32,
                format!("`{}` came before `initialize`", r.method),
            ))?,
            Some(Message::Notification(n)) if n.method == "exit" => {
                return Err("it said `exit` first".to_string())
            }
            Some(_) => {}
            None => return Err("the connection closed first".to_string()),
        }
    }
}

struct Server<'w> {
    wire: Wire<'w>,
    resolver: FsResolver,
    client: ClientSupport,
    /// Open documents by URI text (a `Uri` hashes by its text anyway).
    documents: HashMap<String, Document>,
    stdlib: StdlibFiles,
    shutting_down: bool,
}

/// A handler's failure, answered to the client as a response error.
struct Failure {
    code: ErrorCode,
    message: String,
}

impl Server<'_> {
    fn run(&mut self) -> Result<Ended, String> {
        while let Some(message) = self.wire.receive()? {
            match message {
                Message::Request(request) => self.request(request)?,
                Message::Notification(n) if n.method == "exit" => {
                    return Ok(if self.shutting_down {
                        Ended::Orderly
                    } else {
                        Ended::Abruptly
                    });
                }
                Message::Notification(n) => self.notification(n)?,
                // The server sends no requests, so expects no responses.
                Message::Response(_) => {}
            }
        }
        Ok(Ended::Abruptly)
    }

    fn send(&mut self, message: impl Into<Message>) -> Result<(), String> {
        self.wire.send(message)
    }

    fn request(&mut self, request: Request) -> Result<(), String> {
        let id = request.id.clone();
        if self.shutting_down {
            return self.send(Response::new_err(
                id,
                ErrorCode::InvalidRequest as i32,
                "the server is shutting down".to_string(),
            ));
        }
        if request.method == "shutdown" {
            self.shutting_down = true;
            return self.send(Response::new_ok(id, ()));
        }
        let method = request.method.clone();
        let answer = guarded(&method, || self.answer(request));
        self.send(respond(id, answer))
    }

    fn answer(&mut self, request: Request) -> Result<Value, Failure> {
        let Request { method, params, .. } = request;
        match method.as_str() {
            HoverRequest::METHOD => {
                let p: HoverParams = parse(params)?;
                let Some((doc, offset)) =
                    located(&self.documents, &p.text_document_position_params)
                else {
                    return Ok(Value::Null);
                };
                let markdown = self.client.hover_markdown;
                let answer = doc
                    .context()
                    .and_then(|c| hover::hover(c, &doc.text, offset, markdown));
                to_value(answer)
            }
            GotoDefinition::METHOD => {
                let p: GotoDefinitionParams = parse(params)?;
                let Some((doc, offset)) =
                    located(&self.documents, &p.text_document_position_params)
                else {
                    return Ok(Value::Null);
                };
                let answer = doc.context().and_then(|compiled| {
                    let (file, span) = definition::definition(compiled, offset)?;
                    locations::location(compiled, &doc.uri, file, &span, &mut self.stdlib)
                });
                to_value(answer.map(GotoDefinitionResponse::Scalar))
            }
            Completion::METHOD => {
                let p: lsp_types::CompletionParams = parse(params)?;
                let Some((doc, offset)) = located(&self.documents, &p.text_document_position)
                else {
                    return Ok(Value::Null);
                };
                let items = completion::complete(
                    doc.context(),
                    &doc.text,
                    offset,
                    self.client.completion_markdown,
                );
                to_value(CompletionResponse::Array(items))
            }
            DocumentSymbolRequest::METHOD => {
                let p: DocumentSymbolParams = parse(params)?;
                let Some(doc) = self.documents.get(p.text_document.uri.as_str()) else {
                    return Ok(Value::Null);
                };
                // The outline needs only the syntax tree; parse afresh if the last check
                // did not finish.
                let reparsed;
                let module = match doc.context().and_then(|c| c.root_parsed()) {
                    Some(parsed) => &parsed.module,
                    None => {
                        reparsed = crate::syntax::parse_file(0, &doc.text);
                        &reparsed.module
                    }
                };
                let hierarchical = self.client.hierarchical_symbols;
                to_value(symbols::symbols(module, &doc.text, &doc.uri, hierarchical))
            }
            Formatting::METHOD => {
                let p: DocumentFormattingParams = parse(params)?;
                let Some(doc) = self.documents.get(p.text_document.uri.as_str()) else {
                    return Ok(Value::Null);
                };
                to_value(formatting::format_document(&doc.text))
            }
            _ => Err(Failure {
                code: ErrorCode::MethodNotFound,
                message: format!("`{method}` is not supported by the synapse language server"),
            }),
        }
    }

    fn notification(&mut self, n: Notification) -> Result<(), String> {
        let method = n.method.clone();
        let handled = catch_unwind(AssertUnwindSafe(|| self.handle_notification(n)));
        match handled {
            Ok(result) => result,
            Err(_) => {
                eprintln!(
                    "synapse lsp: the handler of `{method}` failed; the notification was dropped"
                );
                Ok(())
            }
        }
    }

    fn handle_notification(&mut self, n: Notification) -> Result<(), String> {
        match n.method.as_str() {
            DidOpenTextDocument::METHOD => {
                let Ok(p) =
                    serde_json::from_value::<lsp_types::DidOpenTextDocumentParams>(n.params)
                else {
                    return Ok(());
                };
                let doc = p.text_document;
                let uri = doc.uri.clone();
                self.documents.insert(
                    uri.as_str().to_string(),
                    Document::new(doc.uri, doc.version, doc.text),
                );
                self.recheck(&uri)
            }
            DidChangeTextDocument::METHOD => {
                let Ok(p) =
                    serde_json::from_value::<lsp_types::DidChangeTextDocumentParams>(n.params)
                else {
                    return Ok(());
                };
                let uri = p.text_document.uri;
                let Some(doc) = self.documents.get_mut(uri.as_str()) else {
                    return Ok(());
                };
                doc.apply(p.text_document.version, p.content_changes);
                self.recheck(&uri)
            }
            DidCloseTextDocument::METHOD => {
                let Ok(p) =
                    serde_json::from_value::<lsp_types::DidCloseTextDocumentParams>(n.params)
                else {
                    return Ok(());
                };
                let uri = p.text_document.uri;
                self.documents.remove(uri.as_str());
                // A closed document's problems leave the editor's problem list, and
                // documents importing it see the saved file again.
                self.publish(uri.clone(), Vec::new(), None)?;
                self.recheck(&uri)
            }
            // `initialized`, `$/cancelRequest` (every request is answered at once),
            // `$/setTrace`, configuration changes…: nothing to do.
            _ => Ok(()),
        }
    }

    /// Checks the document at `changed` and every other open document (any of them may
    /// import it), each against the unsaved texts of all, and publishes their
    /// diagnostics, the changed document's first.
    fn recheck(&mut self, changed: &Uri) -> Result<(), String> {
        let open: HashMap<String, String> = self
            .documents
            .values()
            .filter(|d| d.path.is_some())
            .map(|d| (d.key(), d.text.clone()))
            .filter(|(key, _)| !key.starts_with("stdlib:"))
            .collect();
        let mut order: Vec<String> = self.documents.keys().cloned().collect();
        order.sort_by_key(|k| k != changed.as_str());
        for key in order {
            self.check_and_publish(&key, &open)?;
        }
        Ok(())
    }

    /// Checks one document's current text and publishes its diagnostics.
    fn check_and_publish(
        &mut self,
        key: &str,
        open: &HashMap<String, String>,
    ) -> Result<(), String> {
        let Some(doc) = self.documents.get_mut(key) else {
            return Ok(());
        };
        let resolver = Overlay {
            files: &self.resolver,
            open,
        };
        if catch_unwind(AssertUnwindSafe(|| doc.check(&resolver))).is_err() {
            eprintln!("synapse lsp: checking {key} failed unexpectedly");
            doc.analysis = None;
            doc.repaired = None;
        }
        let published = match doc.compiled() {
            Some(compiled) => diagnostics::for_document(
                compiled,
                &doc.uri,
                self.client.related_information,
                &mut self.stdlib,
            ),
            None => Vec::new(),
        };
        let (uri, version) = (doc.uri.clone(), Some(doc.version));
        self.publish(uri, published, version)
    }

    fn publish(
        &mut self,
        uri: Uri,
        diagnostics: Vec<lsp_types::Diagnostic>,
        version: Option<i32>,
    ) -> Result<(), String> {
        let params = PublishDiagnosticsParams {
            uri,
            diagnostics,
            version,
        };
        self.send(Notification::new(
            PublishDiagnostics::METHOD.to_string(),
            params,
        ))
    }
}

/// Runs a handler; a panic in it (a bug of ours) becomes an internal error answer.
fn guarded<T>(method: &str, handler: impl FnOnce() -> Result<T, Failure>) -> Result<T, Failure> {
    catch_unwind(AssertUnwindSafe(handler)).unwrap_or_else(|payload| {
        let reason = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".to_string());
        Err(Failure {
            code: ErrorCode::InternalError,
            message: format!("the synapse language server failed on `{method}`: {reason}"),
        })
    })
}

/// The open document a position refers to, and the position as a byte offset.
fn located<'d>(
    documents: &'d HashMap<String, Document>,
    at: &TextDocumentPositionParams,
) -> Option<(&'d Document, usize)> {
    let doc = documents.get(at.text_document.uri.as_str())?;
    let offset = TextLines::new(&doc.text).offset(at.position);
    Some((doc, offset))
}

fn parse<T: DeserializeOwned>(params: Value) -> Result<T, Failure> {
    serde_json::from_value(params).map_err(|e| Failure {
        code: ErrorCode::InvalidParams,
        message: format!("invalid parameters: {e}"),
    })
}

fn to_value(answer: impl serde::Serialize) -> Result<Value, Failure> {
    serde_json::to_value(answer).map_err(|e| Failure {
        code: ErrorCode::InternalError,
        message: format!("the answer could not be encoded: {e}"),
    })
}

fn respond(id: RequestId, answer: Result<Value, Failure>) -> Response {
    match answer {
        Ok(value) => Response {
            id,
            response_result: Ok(value),
        },
        Err(f) => Response::new_err(id, f.code as i32, f.message),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn framed(body: &str) -> Vec<u8> {
        format!("Content-Length: {}\r\n\r\n{body}", body.len()).into_bytes()
    }

    /// Runs a whole session over `input`; returns how it ended and every message sent.
    fn session(input: &[u8]) -> (Result<Ended, String>, Vec<Value>) {
        let mut output = Vec::new();
        let ended = serve(Wire::new(input, &mut output), FsResolver::default());
        let mut answers = Vec::new();
        let mut rest = output.as_slice();
        while !rest.is_empty() {
            let text = std::str::from_utf8(rest).unwrap();
            let (length, after) = text
                .strip_prefix("Content-Length: ")
                .and_then(|t| t.split_once("\r\n\r\n"))
                .unwrap();
            let length: usize = length.parse().unwrap();
            answers.push(serde_json::from_str(&after[..length]).unwrap());
            rest = &after.as_bytes()[length..];
        }
        (ended, answers)
    }

    const INITIALIZE: &str =
        r#"{"jsonrpc":"2.0","id":0,"method":"initialize","params":{"capabilities":{}}}"#;
    const SHUTDOWN: &str = r#"{"jsonrpc":"2.0","id":1,"method":"shutdown"}"#;
    const EXIT: &str = r#"{"jsonrpc":"2.0","method":"exit"}"#;

    #[test]
    fn bad_messages_anywhere_leave_the_session_orderly() {
        // After a header it cannot use, the reader skips to the next `Content-Length:`:
        // each of these is refused on its own.
        let bad = [
            b"Content-Type: x\r\n\r\n{}".to_vec(),
            framed("{bad}"),
            framed("[1,2,3]"),
            b"Content-Length: 99999999999999\r\n\r\n".to_vec(),
        ]
        .concat();
        let input = [
            bad.clone(),
            framed(INITIALIZE),
            bad,
            framed(SHUTDOWN),
            framed(EXIT),
        ]
        .concat();
        let (ended, answers) = session(&input);
        assert_eq!(ended, Ok(Ended::Orderly));
        // initialize, shutdown and 8 refusals.
        assert_eq!(answers.len(), 10, "{answers:?}");
        let codes: Vec<&Value> = answers.iter().map(|a| &a["error"]["code"]).collect();
        let refusals = [-32700, -32700, -32600, -32700];
        assert_eq!(codes[..4], refusals.map(Value::from).each_ref());
        assert_eq!(answers[4]["id"], 0);
        assert!(answers[4]["result"]["capabilities"].is_object());
        assert_eq!(codes[5..9], refusals.map(Value::from).each_ref());
        assert!(answers[..9]
            .iter()
            .all(|a| a["id"] == 0 || a["id"].is_null()));
        assert_eq!(
            answers[9],
            serde_json::json!({"jsonrpc": "2.0", "id": 1, "result": null})
        );
    }

    #[test]
    fn requests_before_initialize_are_refused_and_exit_first_is_an_error() {
        let hover = r#"{"jsonrpc":"2.0","id":5,"method":"textDocument/hover","params":{}}"#;
        let input = [
            framed(hover),
            framed(INITIALIZE),
            framed(SHUTDOWN),
            framed(EXIT),
        ]
        .concat();
        let (ended, answers) = session(&input);
        assert_eq!(ended, Ok(Ended::Orderly));
        assert_eq!(answers[0]["id"], 5);
        assert_eq!(
            answers[0]["error"]["code"],
            ErrorCode::ServerNotInitialized as i32
        );
        let (ended, _) = session(&framed(EXIT));
        assert!(ended.unwrap_err().contains("did not initialise"));
        let (ended, _) = session(b"");
        assert!(ended.unwrap_err().contains("did not initialise"));
        // After initialize, the client going away ends the session abruptly.
        assert_eq!(session(&framed(INITIALIZE)).0, Ok(Ended::Abruptly));
    }

    #[test]
    fn a_panicking_handler_becomes_an_error_answer() {
        let answer: Result<(), Failure> = guarded("textDocument/hover", || panic!("a bug"));
        let failure = answer.err().unwrap();
        assert_eq!(failure.code as i32, ErrorCode::InternalError as i32);
        assert!(
            failure.message.ends_with("`textDocument/hover`: a bug"),
            "{}",
            failure.message
        );
        assert!(guarded("x", || Ok(1)).is_ok());
    }
}
