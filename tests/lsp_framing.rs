//! `synapse lsp` against raw bytes, through the real binary: every kind of input that is
//! not a message (bad JSON, JSON that is not JSON-RPC, bad UTF-8, bad or missing
//! `Content-Length`, bodies over the 64 MiB limit) is answered with a JSON-RPC error and
//! the session goes on, before `initialize` and after it; LF-only headers are served.
//! Every test ends with an orderly `shutdown` and `exit` (exit code 0).

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::thread;
use std::time::Duration;

use serde_json::{json, Value};

/// How long any one answer may take before the test fails instead of hanging.
const PATIENCE: Duration = Duration::from_secs(20);

struct Server {
    child: Child,
    stdin: ChildStdin,
    answers: Receiver<Value>,
}

impl Server {
    fn start() -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_synapse"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("synapse lsp starts");
        let stdin = child.stdin.take().unwrap();
        let stdout = child.stdout.take().unwrap();
        // Answers are read on a thread so that a server that stops answering fails the
        // test after PATIENCE rather than blocking it.
        let (send, answers) = mpsc::channel();
        thread::spawn(move || {
            let mut out = BufReader::new(stdout);
            loop {
                let mut length = None;
                loop {
                    let mut line = String::new();
                    if out.read_line(&mut line).unwrap_or(0) == 0 {
                        return;
                    }
                    if line == "\r\n" {
                        break;
                    }
                    let header = line.strip_prefix("Content-Length: ");
                    length = header.map(|n| n.trim().parse::<usize>().unwrap());
                }
                let mut body = vec![0; length.expect("the server frames with Content-Length")];
                out.read_exact(&mut body).unwrap();
                if send.send(serde_json::from_slice(&body).unwrap()).is_err() {
                    return;
                }
            }
        });
        Server {
            child,
            stdin,
            answers,
        }
    }

    fn write(&mut self, bytes: &[u8]) {
        self.stdin.write_all(bytes).unwrap();
        self.stdin.flush().unwrap();
    }

    fn send(&mut self, message: Value) {
        self.write(&framed(&message.to_string()));
    }

    fn receive(&mut self) -> Value {
        self.answers
            .recv_timeout(PATIENCE)
            .expect("the server answers")
    }

    /// Sends `bad` and expects one error answer with `code` (and a null id).
    fn refused(&mut self, bad: &[u8], code: i64) -> String {
        self.write(bad);
        let answer = self.receive();
        assert_eq!(answer["error"]["code"], code, "{answer}");
        assert_eq!(answer["id"], Value::Null, "{answer}");
        answer["error"]["message"].as_str().unwrap().to_string()
    }

    fn initialize(&mut self) {
        self.send(json!({"jsonrpc": "2.0", "id": 0, "method": "initialize",
                         "params": {"capabilities": {}}}));
        let answer = self.receive();
        assert_eq!(
            answer["result"]["serverInfo"]["name"], "synapse",
            "{answer}"
        );
    }

    /// Opens a document with one unknown name and expects its diagnostic: the session
    /// really goes on, not just the framing.
    fn still_checks(&mut self) {
        let item = json!({"uri": "file:///tmp/lsp_framing_a.syn", "languageId": "synapse",
                          "version": 1, "text": "concept a = b\n"});
        self.send(json!({"jsonrpc": "2.0", "method": "textDocument/didOpen",
                         "params": {"textDocument": item}}));
        let published = self.receive();
        assert_eq!(published["method"], "textDocument/publishDiagnostics");
        assert_eq!(published["params"]["diagnostics"][0]["code"], "E0201");
    }

    /// `shutdown` and `exit`; returns what the server logged.
    fn finish(mut self) -> String {
        self.send(json!({"jsonrpc": "2.0", "id": 99, "method": "shutdown"}));
        assert_eq!(
            self.receive(),
            json!({"jsonrpc": "2.0", "id": 99, "result": null})
        );
        self.send(json!({"jsonrpc": "2.0", "method": "exit"}));
        let status = self.child.wait().unwrap();
        assert_eq!(status.code(), Some(0));
        let mut log = String::new();
        self.child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut log)
            .unwrap();
        log
    }
}

/// The most memory the process has held (Linux's `VmHWM`), where the system says.
fn peak_memory_kb(child: &Child) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).ok()?;
    let line = status.lines().find_map(|l| l.strip_prefix("VmHWM:"))?;
    line.trim().trim_end_matches("kB").trim().parse().ok()
}

fn framed(body: &str) -> Vec<u8> {
    [
        format!("Content-Length: {}\r\n\r\n", body.len()).as_bytes(),
        body.as_bytes(),
    ]
    .concat()
}

/// Sends `bad` before `initialize` and again in the session; each time it must be refused
/// with `code` and the session must go on. Returns the server's log.
fn survives(bad: &[u8], code: i64) -> String {
    let mut server = Server::start();
    let first = server.refused(bad, code);
    server.initialize();
    let second = server.refused(bad, code);
    assert_eq!(first, second);
    server.still_checks();
    let log = server.finish();
    assert_eq!(
        log.matches(&format!("synapse lsp: {first}\n")).count(),
        2,
        "{log}"
    );
    log
}

#[test]
fn a_body_that_is_not_json_is_a_parse_error() {
    survives(&framed("{bad}"), -32700);
}

#[test]
fn a_lone_surrogate_escape_is_a_parse_error() {
    survives(
        &framed(r#"{"jsonrpc":"2.0","method":"x","params":"\ud800"}"#),
        -32700,
    );
}

#[test]
fn a_body_that_is_not_utf8_is_a_parse_error() {
    let bad = b"{\"jsonrpc\":\"2.0\",\"method\":\"x\xff\"}";
    let header = format!("Content-Length: {}\r\n\r\n", bad.len());
    let log = survives(&[header.as_bytes(), bad].concat(), -32700);
    assert!(log.contains("not UTF-8"), "{log}");
}

#[test]
fn json_that_is_not_a_message_is_an_invalid_request() {
    survives(&framed("[1,2,3]"), -32600);
    // With a readable id, the refusal carries it.
    let mut server = Server::start();
    server.initialize();
    server.write(&framed(r#"{"jsonrpc":"2.0","id":7,"method":42}"#));
    let answer = server.receive();
    assert_eq!(
        (&answer["id"], &answer["error"]["code"]),
        (&json!(7), &json!(-32600))
    );
    server.finish();
}

#[test]
fn a_header_without_content_length_is_skipped() {
    let log = survives(b"Content-Type: application/json\r\n\r\n{}", -32700);
    assert!(log.contains("without `Content-Length`"), "{log}");
}

#[test]
fn a_content_length_that_is_not_a_number_is_skipped() {
    let log = survives(b"Content-Length: twelve\r\n\r\n{\"a\": 1}", -32700);
    assert!(
        log.contains("`Content-Length: twelve` is not a length"),
        "{log}"
    );
}

#[test]
fn lf_only_headers_are_served() {
    let mut server = Server::start();
    let initialize =
        r#"{"jsonrpc":"2.0","id":0,"method":"initialize","params":{"capabilities":{}}}"#;
    server.write(format!("Content-Length: {}\n\n{initialize}", initialize.len()).as_bytes());
    assert_eq!(server.receive()["id"], 0);
    let shutdown = r#"{"jsonrpc":"2.0","id":1,"method":"shutdown"}"#;
    server.write(format!("Content-Length: {}\n\n{shutdown}", shutdown.len()).as_bytes());
    assert_eq!(server.receive()["id"], 1);
    server.write(b"Content-Length: 33\n\n{\"jsonrpc\":\"2.0\",\"method\":\"exit\"}");
    assert_eq!(server.child.wait().unwrap().code(), Some(0));
}

#[test]
fn bodies_over_the_limit_are_refused_at_once_and_cost_no_memory() {
    for length in ["99999999999999", "2000000000", "67108865"] {
        let bad = format!("Content-Length: {length}\r\n\r\n");
        let mut server = Server::start();
        let message = server.refused(bad.as_bytes(), -32700);
        assert!(
            message.contains("over the limit of 67108864 bytes (64 MiB)"),
            "{message}"
        );
        server.initialize();
        server.refused(bad.as_bytes(), -32700);
        server.still_checks();
        // Before, `2000000000` made the server take 2 GB waiting for the body.
        if let Some(peak) = peak_memory_kb(&server.child) {
            assert!(peak < 100_000, "the server peaked at {peak} kB");
        }
        let log = server.finish();
        assert!(log.contains(&format!("a message of {length} bytes is over the limit")));
    }
}

#[test]
fn a_body_within_the_limit_is_read_as_it_arrives() {
    // 60 MB declared, 1 byte sent: the server waits for the body without allocating it,
    // and the client going away ends the session (exit 1, as any abrupt end).
    let mut server = Server::start();
    server.initialize();
    server.write(b"Content-Length: 60000000\r\n\r\n{");
    thread::sleep(Duration::from_millis(300));
    if let Some(peak) = peak_memory_kb(&server.child) {
        assert!(peak < 50_000, "the server peaked at {peak} kB");
    }
    drop(server.stdin);
    assert_eq!(server.child.wait().unwrap().code(), Some(1));
}
