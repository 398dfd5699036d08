//! The LLM backend against a tiny in-process mock of a chat-completions endpoint on
//! 127.0.0.1: request shape, answer validation, the one retry, configuration, and hostile
//! endpoints (answers without end, answers that drip), also through `synapse sketch`. No
//! test needs a network beyond loopback.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::{mpsc, Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use synapse::nl::{contingency_vocabulary, ExplanationParser, LlmConfig, LlmParser, NlError};

/// Serves one canned chat-completion per connection, in order, and records each request
/// body. Returns the URL, the recorded requests and a guard: the mock keeps every
/// connection open until the guard is dropped, like a server that ignores
/// `Connection: close`, so the client must stop reading at the end of the body.
/// Each request's head (request line and headers) and JSON body.
type Requests = Arc<Mutex<Vec<(String, Value)>>>;

fn mock(answers: Vec<String>, chunked: bool) -> (String, Requests, mpsc::Sender<()>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!(
        "http://{}/v1/chat/completions",
        listener.local_addr().unwrap()
    );
    let seen = Arc::new(Mutex::new(Vec::new()));
    let log = Arc::clone(&seen);
    let (guard, released) = mpsc::channel::<()>();
    thread::spawn(move || {
        let mut open = Vec::new();
        for answer in answers {
            let (mut stream, _) = listener.accept().unwrap();
            log.lock().unwrap().push(read_request(&stream));
            let reply = json!({"choices": [{"message": {"role": "assistant", "content": answer}}]})
                .to_string();
            let response = if chunked {
                let (a, b) = reply.split_at(reply.len() / 2);
                format!(
                    "HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n{:x}\r\n{a}\r\n{:x}\r\n{b}\r\n0\r\n\r\n",
                    a.len(),
                    b.len()
                )
            } else {
                format!(
                    "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{reply}",
                    reply.len()
                )
            };
            stream.write_all(response.as_bytes()).unwrap();
            open.push(stream);
        }
        // Returns when the test drops the guard.
        let _ = released.recv();
        drop(open);
    });
    (url, seen, guard)
}

/// Reads one request from `stream`: its head (request line and headers) and JSON body.
fn read_request(stream: &TcpStream) -> (String, Value) {
    let mut reader = BufReader::new(stream);
    let mut head = String::new();
    let mut length = 0;
    loop {
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
        if line == "\r\n" || line.is_empty() {
            break;
        }
        if let Some(v) = line.to_ascii_lowercase().strip_prefix("content-length:") {
            length = v.trim().parse().unwrap();
        }
        head.push_str(&line);
    }
    let mut body = vec![0; length];
    reader.read_exact(&mut body).unwrap();
    (head, serde_json::from_slice(&body).unwrap())
}

/// An endpoint that answers every request with `head`, then feeds the connection with
/// `rest` until the client hangs up (a write fails).
fn hostile(head: &'static str, rest: fn(&mut TcpStream) -> std::io::Result<()>) -> String {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!(
        "http://{}/v1/chat/completions",
        listener.local_addr().unwrap()
    );
    thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(mut stream) = stream else { return };
            thread::spawn(move || {
                read_request(&stream);
                let _ = stream
                    .write_all(head.as_bytes())
                    .and_then(|()| rest(&mut stream));
            });
        }
    });
    url
}

/// Sends 64 KiB of JSON-looking text after another, without end.
fn endless(stream: &mut TcpStream) -> std::io::Result<()> {
    let chunk = "[1,".repeat((64 << 10) / 3);
    loop {
        stream.write_all(chunk.as_bytes())?;
    }
}

/// Sends one byte every 100 ms, without end: every read succeeds in time.
fn drip(stream: &mut TcpStream) -> std::io::Result<()> {
    loop {
        stream.write_all(b" ")?;
        thread::sleep(Duration::from_millis(100));
    }
}

fn parser_with_timeout(url: &str, timeout_secs: u64) -> LlmParser {
    LlmParser::new(LlmConfig {
        url: url.to_string(),
        model: "mock-model".to_string(),
        key: None,
        timeout_secs,
    })
}

fn parser(url: &str) -> LlmParser {
    LlmParser::new(LlmConfig {
        url: url.to_string(),
        model: "mock-model".to_string(),
        key: Some("sk-test".to_string()),
        timeout_secs: 10,
    })
}

const SENTENCE: &str =
    "This is not safe since it is not far from bushes, even though its on a sidewalk.";

#[test]
fn a_valid_answer_becomes_a_parse() {
    let answer = r#"```json
{"label": "unsafe", "cnf": [["is_on(sidewalk)"], ["not is_far_away_from(bush, ?)"]], "unknown": [], "unknown_predicates": []}
```"#;
    let (url, seen, _guard) = mock(vec![answer.to_string()], false);
    let p = parser(&url)
        .parse(SENTENCE, &contingency_vocabulary(), None)
        .unwrap();
    assert_eq!(p.label.as_deref(), Some("unsafe"));
    assert_eq!(
        p.cnf_text(),
        "is_on(sidewalk) and not is_far_away_from(bush, ?)"
    );
    let seen = seen.lock().unwrap();
    assert_eq!(seen.len(), 1);
    let (head, body) = &seen[0];
    assert!(head.starts_with("POST /v1/chat/completions HTTP/1.1"));
    assert!(head.contains("Authorization: Bearer sk-test"));
    assert_eq!(body["model"], "mock-model");
    let system = body["messages"][0]["content"].as_str().unwrap();
    assert!(system.contains("is_far_away_from(object, ?)"));
    assert!(system.contains("Terrains: sidewalk, grass"));
    assert!(body["messages"][1]["content"]
        .as_str()
        .unwrap()
        .contains(SENTENCE));
}

#[test]
fn a_rejected_answer_is_retried_once_with_the_error() {
    let bad = r#"{"label": "unsafe", "cnf": [["is_near(bush, ?)"]]}"#;
    let good = r#"{"label": "unsafe", "cnf": [["is_close_to(bush, ?)"]], "unknown_predicates": ["in the shade"]}"#;
    let (url, seen, _guard) = mock(vec![bad.to_string(), good.to_string()], true);
    let p = parser(&url)
        .parse(SENTENCE, &contingency_vocabulary(), None)
        .unwrap();
    assert_eq!(p.cnf_text(), "is_close_to(bush, ?)");
    assert_eq!(p.unknown_predicates, vec!["in the shade"]);
    let seen = seen.lock().unwrap();
    assert_eq!(seen.len(), 2);
    let retry = &seen[1].1["messages"];
    assert_eq!(retry.as_array().unwrap().len(), 4);
    assert!(retry[3]["content"].as_str().unwrap().contains("is_near"));
}

#[test]
fn two_rejections_are_an_error() {
    let bad = r#"{"label": "maybe", "cnf": []}"#;
    let (url, _, _guard) = mock(vec![bad.to_string(), "no json at all".to_string()], false);
    let err = parser(&url)
        .parse(SENTENCE, &contingency_vocabulary(), None)
        .unwrap_err();
    assert!(matches!(err, NlError::Malformed { .. }), "{err:?}");
}

#[test]
fn a_forced_label_overrides_the_model() {
    let answer = r#"{"label": "safe", "cnf": [["is_on(person)"]]}"#;
    let fixed = r#"{"label": "safe", "cnf": [["is_on(sidewalk)"]]}"#;
    let (url, _, _guard) = mock(vec![answer.to_string(), fixed.to_string()], false);
    let p = parser(&url)
        .parse(
            "On the sidewalk.",
            &contingency_vocabulary(),
            Some("unsafe"),
        )
        .unwrap();
    assert_eq!(p.label.as_deref(), Some("unsafe"));
    assert_eq!(p.cnf_text(), "is_on(sidewalk)");
}

#[test]
fn https_and_dead_endpoints_fail_cleanly() {
    let v = contingency_vocabulary();
    let err = parser("https://api.example.org/v1/chat/completions")
        .parse(SENTENCE, &v, None)
        .unwrap_err();
    assert!(matches!(err, NlError::Config(ref m) if m.contains("proxy")));
    // A port nobody listens on: bind one, then drop the listener.
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let err = parser(&format!("http://127.0.0.1:{port}/v1"))
        .parse(SENTENCE, &v, None)
        .unwrap_err();
    assert!(matches!(err, NlError::Transport(_)));
}

#[test]
fn configuration_from_environment_and_toml() {
    let env = |vars: &'static [(&'static str, &'static str)]| {
        move |name: &str| {
            vars.iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| v.to_string())
        }
    };
    assert_eq!(LlmConfig::from_lookup(env(&[])).unwrap(), None);
    let c = LlmConfig::from_lookup(env(&[
        (
            "SYNAPSE_LLM_URL",
            "http://127.0.0.1:8000/v1/chat/completions",
        ),
        ("SYNAPSE_LLM_MODEL", "llama"),
    ]))
    .unwrap()
    .unwrap();
    assert_eq!((c.model.as_str(), c.key.as_deref()), ("llama", None));
    assert!(matches!(
        LlmConfig::from_lookup(env(&[("SYNAPSE_LLM_URL", "http://x/")])),
        Err(NlError::Config(_))
    ));
    let c = LlmConfig::from_toml(
        "url = \"http://127.0.0.1:9/v1\"\nmodel = \"m\"\nkey = \"k\"\ntimeout_secs = 5\n",
    )
    .unwrap();
    assert_eq!((c.key.as_deref(), c.timeout_secs), (Some("k"), 5));
    assert!(LlmConfig::from_toml("model = \"m\"").is_err());
    assert!(
        LlmConfig::from_toml("url = \"http://h/v1\"\nmodel = \"m\"\ntimeout_secs = 0").is_err()
    );
}

/// Parses with the endpoint at `url`, expects the size-limit error, and returns how long
/// it took.
fn refused_as_too_large(url: &str) -> Duration {
    let started = Instant::now();
    let err = parser(url)
        .parse(SENTENCE, &contingency_vocabulary(), None)
        .unwrap_err();
    assert!(
        matches!(&err, NlError::Transport(m) if m.contains("larger than 16 MiB")),
        "{err:?}"
    );
    started.elapsed()
}

#[test]
fn an_endless_answer_stops_at_the_size_limit() {
    let url = hostile(
        "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\n\r\n",
        endless,
    );
    // Not a hang: the cap is reached in well under the generous bound.
    assert!(refused_as_too_large(&url) < Duration::from_secs(30));
}

#[test]
fn a_declared_answer_over_the_size_limit_is_refused_unread() {
    let url = hostile(
        "HTTP/1.1 200 OK\r\nContent-Length: 100000000000\r\n\r\n",
        drip,
    );
    // Before the 10 s timeout: the header alone says it.
    assert!(refused_as_too_large(&url) < Duration::from_secs(9));
}

#[test]
fn the_timeout_bounds_the_whole_request_however_slowly_the_answer_drips() {
    // Before, the timeout was per read: this answer (100 000 bytes, one per 100 ms) held
    // the parser for almost three hours against a 1 s timeout.
    let url = hostile("HTTP/1.1 200 OK\r\nContent-Length: 100000\r\n\r\n", drip);
    let started = Instant::now();
    let err = parser_with_timeout(&url, 1)
        .parse(SENTENCE, &contingency_vocabulary(), None)
        .unwrap_err();
    let took = started.elapsed();
    assert!(
        matches!(&err, NlError::Transport(m) if m.contains("no complete answer within 1 s")),
        "{err:?}"
    );
    // Transport failures are not retried: one request, one timeout.
    assert!(
        took >= Duration::from_millis(900) && took < Duration::from_secs(30),
        "{took:?}"
    );
}

#[test]
fn the_timeout_comes_from_the_environment() {
    let with = |timeout: &'static str| {
        LlmConfig::from_lookup(move |name| match name {
            "SYNAPSE_LLM_URL" => Some("http://127.0.0.1:9/v1".to_string()),
            "SYNAPSE_LLM_MODEL" => Some("m".to_string()),
            "SYNAPSE_LLM_TIMEOUT" => Some(timeout.to_string()),
            _ => None,
        })
    };
    assert_eq!(with("5").unwrap().unwrap().timeout_secs, 5);
    assert_eq!(with(" ").unwrap().unwrap().timeout_secs, 60);
    for bad in ["0", "-1", "1.5", "soon", "99999999999999999999999"] {
        assert!(
            matches!(with(bad), Err(NlError::Config(ref m)) if m.contains("SYNAPSE_LLM_TIMEOUT")),
            "{bad}"
        );
    }
}

/// `synapse sketch` on an example with the LLM backend at `url`.
fn sketch_with_llm(url: &str) -> (std::process::Output, Duration) {
    let started = Instant::now();
    let out = assert_cmd::Command::cargo_bin("synapse")
        .unwrap()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "sketch",
            "examples/contingency_sketch.syn",
            "--says",
            SENTENCE,
        ])
        .env("SYNAPSE_LLM_URL", url)
        .env("SYNAPSE_LLM_MODEL", "mock-model")
        .env("SYNAPSE_LLM_TIMEOUT", "1")
        .env_remove("SYNAPSE_LLM_KEY")
        .timeout(Duration::from_secs(60))
        .output()
        .unwrap();
    (out, started.elapsed())
}

#[test]
fn sketch_gives_up_on_a_dripping_or_endless_endpoint() {
    let url = hostile("HTTP/1.1 200 OK\r\nContent-Length: 100000\r\n\r\n", drip);
    let (out, took) = sketch_with_llm(&url);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("no complete answer within 1 s"), "{stderr}");
    assert!(took < Duration::from_secs(30), "{took:?}");

    let url = hostile("HTTP/1.1 200 OK\r\n\r\n", endless);
    let (out, _) = sketch_with_llm(&url);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("larger than 16 MiB"), "{stderr}");
}
