//! Reading the LSP base protocol (`Content-Length` headers, then a JSON body) from a byte
//! stream that may be careless or hostile.
//!
//! Takes the client's raw bytes and produces [`Frame`]s: a message the server loop can
//! handle, or an [`Invalid`] saying why some input is not one (the server answers it with
//! a JSON-RPC error and goes on, see [`super::wire`]). The reader never fails on what the
//! client sends; only the stream itself failing is an error.
//!
//! What is accepted: header lines `Name: value` ended by `\r\n` or a bare `\n`, names in
//! any case, any spacing around the value, blank lines between messages; only
//! `Content-Length` is read. A body may be at most [`MAX_MESSAGE_BYTES`] (64 MiB), and
//! memory grows only as body bytes arrive, so a header promising 2 GB costs nothing until
//! they come. A header line may be at most [`MAX_HEADER_LINE`] bytes.
//!
//! Recovery: a body that is not JSON, or JSON that is not a message, costs only itself,
//! since its length was known. After a header the reader cannot use (no or a non-numeric
//! `Content-Length`, a line that is not a header, a body over the limit) it discards input
//! up to the next `Content-Length:` (in any case, anywhere, even in the middle of a line)
//! and reads on from there.

use std::io::{self, BufRead};

use lsp_server::Message;
use serde_json::Value;

/// The largest body the server reads. A `.syn` program is a few kilobytes; 64 MiB leaves
/// room for any real document while bounding what one message can make the server hold.
pub const MAX_MESSAGE_BYTES: u64 = 64 << 20;

/// The longest header line, ending included. Real headers are a few dozen bytes.
pub const MAX_HEADER_LINE: usize = 8 << 10;

/// JSON-RPC's "Parse error": what arrived cannot be read as a message at all.
pub const PARSE_ERROR: i32 = -32700;
/// JSON-RPC's "Invalid Request": valid JSON, but not a request, notification or response.
pub const INVALID_REQUEST: i32 = -32600;

/// The header that frames every message, lower-cased for matching in any case. It has no
/// proper prefix that is also a suffix, which keeps the resynchronising scan trivial.
const CONTENT_LENGTH: &[u8] = b"content-length:";

/// What one read produced.
#[derive(Debug)]
pub enum Frame {
    Message(Message),
    Invalid(Invalid),
}

/// Input that is not a message, and what to answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    /// [`PARSE_ERROR`] or [`INVALID_REQUEST`].
    pub code: i32,
    /// The message's `id` when it is valid JSON with a usable one, else `null`.
    pub id: Value,
    pub reason: String,
}

impl Invalid {
    fn parse_error(reason: String) -> Self {
        Invalid {
            code: PARSE_ERROR,
            id: Value::Null,
            reason,
        }
    }
}

/// Where the next read starts.
enum Position {
    /// At the start of a header block (or of blank lines before one).
    Clean,
    /// Somewhere unknown: discard input up to the next `Content-Length:`.
    Lost,
    /// This header line, found inside a line that was not a header, starts the next block.
    Carried(Vec<u8>),
}

/// Reads [`Frame`]s from `input`.
pub struct FrameReader<R> {
    input: R,
    limit: u64,
    position: Position,
}

enum Line {
    /// A whole line, without its `\n` or `\r\n`.
    Complete,
    /// [`MAX_HEADER_LINE`] bytes without a line end.
    TooLong,
    /// The input ended (a partial line is dropped with it).
    End,
}

enum Header {
    Length(u64),
    /// The header cannot frame a message; the position has been updated.
    Unusable(String),
    End,
}

impl<R: BufRead> FrameReader<R> {
    pub fn new(input: R) -> Self {
        Self::with_limit(input, MAX_MESSAGE_BYTES)
    }

    /// A reader with another body limit (tests use small ones).
    pub fn with_limit(input: R, limit: u64) -> Self {
        FrameReader {
            input,
            limit,
            position: Position::Clean,
        }
    }

    /// The next frame, or `None` when the input ends (the client went away).
    pub fn next_frame(&mut self) -> io::Result<Option<Frame>> {
        let first_line = match std::mem::replace(&mut self.position, Position::Clean) {
            Position::Clean => None,
            Position::Carried(line) => Some(line),
            Position::Lost => {
                if !self.skip_to_content_length()? {
                    return Ok(None);
                }
                let mut line = CONTENT_LENGTH.to_vec();
                match self.read_line(&mut line)? {
                    Line::Complete => Some(line),
                    Line::End => return Ok(None),
                    Line::TooLong => {
                        self.position = Position::Lost;
                        return Ok(Some(Frame::Invalid(Invalid::parse_error(too_long()))));
                    }
                }
            }
        };
        match self.read_header(first_line)? {
            Header::End => Ok(None),
            Header::Unusable(reason) => Ok(Some(Frame::Invalid(Invalid::parse_error(reason)))),
            Header::Length(n) if n > self.limit => {
                self.position = Position::Lost;
                Ok(Some(Frame::Invalid(Invalid::parse_error(format!(
                    "a message of {n} bytes is over the limit of {} bytes ({}); it was skipped",
                    self.limit,
                    in_units(self.limit)
                )))))
            }
            Header::Length(n) => Ok(self.read_body(n)?.map(|body| decode(&body))),
        }
    }

    /// Reads one header block, starting with `first_line` when one was already read.
    fn read_header(&mut self, mut first_line: Option<Vec<u8>>) -> io::Result<Header> {
        let mut length = None;
        let mut started = false;
        loop {
            let line = match first_line.take() {
                Some(line) => line,
                None => {
                    let mut line = Vec::new();
                    match self.read_line(&mut line)? {
                        Line::Complete => line,
                        Line::End => return Ok(Header::End),
                        Line::TooLong => return Ok(self.lost(too_long())),
                    }
                }
            };
            if line.is_empty() {
                if started {
                    break;
                }
                // Blank lines before a header block are tolerated: some clients end a
                // body with a line end.
                continue;
            }
            started = true;
            let header = line
                .iter()
                .position(|&b| b == b':')
                .filter(|&colon| is_token(&line[..colon]));
            let Some(colon) = header else {
                return Ok(self.not_a_header(line));
            };
            if line[..colon].eq_ignore_ascii_case(&CONTENT_LENGTH[..CONTENT_LENGTH.len() - 1]) {
                length = Some(parse_length(&line[colon + 1..]));
            }
        }
        Ok(match length {
            Some(Ok(n)) => Header::Length(n),
            Some(Err(reason)) => self.lost(reason),
            None => self.lost("a header without `Content-Length`".to_string()),
        })
    }

    fn lost(&mut self, reason: String) -> Header {
        self.position = Position::Lost;
        Header::Unusable(reason)
    }

    /// A line that is not `Name: value`: the rest of a body whose `Content-Length` was too
    /// short, or noise. A header that starts inside it starts the next block.
    fn not_a_header(&mut self, line: Vec<u8>) -> Header {
        let reason = format!(
            "`{}` is not a header line",
            excerpt(&String::from_utf8_lossy(&line))
        );
        match find_content_length(&line) {
            Some(at) => {
                self.position = Position::Carried(line[at..].to_vec());
                Header::Unusable(reason)
            }
            None => self.lost(reason),
        }
    }

    /// Appends one line to `line` (at most [`MAX_HEADER_LINE`] bytes in all).
    fn read_line(&mut self, line: &mut Vec<u8>) -> io::Result<Line> {
        loop {
            let room = MAX_HEADER_LINE.saturating_sub(line.len());
            let buf = fill(&mut self.input)?;
            if buf.is_empty() {
                return Ok(Line::End);
            }
            let window = &buf[..buf.len().min(room)];
            if let Some(end) = window.iter().position(|&b| b == b'\n') {
                line.extend_from_slice(&window[..end]);
                self.input.consume(end + 1);
                if line.last() == Some(&b'\r') {
                    line.pop();
                }
                return Ok(Line::Complete);
            }
            let taken = window.len();
            line.extend_from_slice(window);
            self.input.consume(taken);
            if line.len() >= MAX_HEADER_LINE {
                return Ok(Line::TooLong);
            }
        }
    }

    /// Discards input through the next `Content-Length:` (in any case); `false` when the
    /// input ends first.
    fn skip_to_content_length(&mut self) -> io::Result<bool> {
        let mut matched = 0;
        loop {
            let buf = fill(&mut self.input)?;
            if buf.is_empty() {
                return Ok(false);
            }
            let mut used = 0;
            let mut found = false;
            for &b in buf {
                used += 1;
                matched = advance(matched, b);
                if matched == CONTENT_LENGTH.len() {
                    found = true;
                    break;
                }
            }
            self.input.consume(used);
            if found {
                return Ok(true);
            }
        }
    }

    /// Reads a body of `n` bytes, growing the buffer only as bytes arrive; `None` when the
    /// input ends first.
    fn read_body(&mut self, n: u64) -> io::Result<Option<Vec<u8>>> {
        let mut body = Vec::new();
        let mut left = n;
        while left > 0 {
            let buf = fill(&mut self.input)?;
            if buf.is_empty() {
                return Ok(None);
            }
            let take = buf.len().min(usize::try_from(left).unwrap_or(usize::MAX));
            body.extend_from_slice(&buf[..take]);
            self.input.consume(take);
            left -= take as u64;
        }
        Ok(Some(body))
    }
}

/// The buffered input, retrying reads a signal interrupted.
fn fill<R: BufRead>(input: &mut R) -> io::Result<&[u8]> {
    while let Err(e) = input.fill_buf() {
        if e.kind() != io::ErrorKind::Interrupted {
            return Err(e);
        }
    }
    // Filled already: this returns the buffer without reading. (Returning the first
    // call's buffer from inside the loop is what the borrow checker cannot accept.)
    input.fill_buf()
}

/// How much of `Content-Length:` is matched after `matched` bytes of it and then `b`.
fn advance(matched: usize, b: u8) -> usize {
    let b = b.to_ascii_lowercase();
    if b == CONTENT_LENGTH[matched] {
        matched + 1
    } else {
        usize::from(b == CONTENT_LENGTH[0])
    }
}

/// Where `Content-Length:` (in any case) starts in `line`.
fn find_content_length(line: &[u8]) -> Option<usize> {
    let mut matched = 0;
    for (i, &b) in line.iter().enumerate() {
        matched = advance(matched, b);
        if matched == CONTENT_LENGTH.len() {
            return Some(i + 1 - CONTENT_LENGTH.len());
        }
    }
    None
}

/// A header name: RFC 9110's token characters.
fn is_token(name: &[u8]) -> bool {
    !name.is_empty()
        && name
            .iter()
            .all(|&b| b.is_ascii_alphanumeric() || b"!#$%&'*+-.^_`|~".contains(&b))
}

fn parse_length(value: &[u8]) -> Result<u64, String> {
    let text = String::from_utf8_lossy(value);
    let text = text.trim();
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_digit()) {
        return Err(format!(
            "`Content-Length: {}` is not a length in bytes",
            excerpt(text)
        ));
    }
    // All digits: the only way to fail is to be larger than any body could be.
    Ok(text.parse::<u64>().unwrap_or(u64::MAX))
}

/// Reads a body as a message, or says why it is not one.
fn decode(body: &[u8]) -> Frame {
    if let Ok(message) = serde_json::from_slice::<Message>(body) {
        return Frame::Message(message);
    }
    if let Err(e) = std::str::from_utf8(body) {
        return Frame::Invalid(Invalid::parse_error(format!(
            "the message is not UTF-8 (from byte {})",
            e.valid_up_to()
        )));
    }
    Frame::Invalid(match serde_json::from_slice::<Value>(body) {
        Err(e) => Invalid::parse_error(format!("the message is not JSON: {e}")),
        Ok(value) => Invalid {
            code: INVALID_REQUEST,
            id: match value.get("id") {
                Some(id @ (Value::Number(_) | Value::String(_))) => id.clone(),
                _ => Value::Null,
            },
            reason: format!(
                "`{}` is JSON but not a JSON-RPC request, notification or response",
                excerpt(&value.to_string())
            ),
        },
    })
}

fn too_long() -> String {
    format!("a header line is longer than {MAX_HEADER_LINE} bytes")
}

fn in_units(bytes: u64) -> String {
    if bytes >= 1 << 20 && bytes.is_multiple_of(1 << 20) {
        format!("{} MiB", bytes >> 20)
    } else {
        format!("{bytes} B")
    }
}

/// The start of client text quoted in a reason, with control characters escaped.
fn excerpt(text: &str) -> String {
    let mut out: String = text.chars().take(60).flat_map(char::escape_debug).collect();
    if text.chars().count() > 60 {
        out.push('…');
    }
    out
}

#[cfg(test)]
mod tests {
    use std::io::BufReader;

    use super::*;

    fn framed(body: &str) -> Vec<u8> {
        format!("Content-Length: {}\r\n\r\n{body}", body.len()).into_bytes()
    }

    const SHUTDOWN: &str = r#"{"jsonrpc":"2.0","id":1,"method":"shutdown"}"#;

    /// What a reader makes of `input`: method names (or `!code reason`) in order. A tiny
    /// buffer makes every scan and line cross buffer boundaries.
    fn frames(input: &[u8], limit: u64) -> Vec<String> {
        let mut reader = FrameReader::with_limit(BufReader::with_capacity(3, input), limit);
        let mut seen = Vec::new();
        while let Some(frame) = reader.next_frame().unwrap() {
            seen.push(match frame {
                Frame::Message(Message::Request(r)) => r.method,
                Frame::Message(Message::Notification(n)) => n.method,
                Frame::Message(Message::Response(r)) => format!("response {}", r.id),
                Frame::Invalid(i) => format!("!{} {} {}", i.code, i.id, i.reason),
            });
            assert!(seen.len() < 100, "no progress: {seen:?}");
        }
        seen
    }

    fn then_shutdown(bad: &[u8]) -> Vec<String> {
        frames(&[bad, &framed(SHUTDOWN)].concat(), MAX_MESSAGE_BYTES)
    }

    #[test]
    fn valid_traffic_is_read_as_before() {
        let input = [
            framed(SHUTDOWN),
            b"content-length:44\r\nContent-Type: application/vscode-jsonrpc; charset=utf-8\r\n\r\n"
                .to_vec(),
            SHUTDOWN.as_bytes().to_vec(),
            framed(r#"{"jsonrpc":"2.0","method":"exit"}"#),
        ]
        .concat();
        assert_eq!(frames(&input, 1000), ["shutdown", "shutdown", "exit"]);
    }

    #[test]
    fn lf_only_headers_and_blank_lines_between_messages_are_accepted() {
        let input = [
            format!("Content-Length: {}\n\n{SHUTDOWN}\r\n\n", SHUTDOWN.len()).into_bytes(),
            framed(SHUTDOWN),
        ]
        .concat();
        assert_eq!(frames(&input, 1000), ["shutdown", "shutdown"]);
    }

    #[test]
    fn bodies_that_are_not_messages_cost_only_themselves() {
        let seen = then_shutdown(&framed("{bad}"));
        assert!(
            seen[0].starts_with("!-32700 null the message is not JSON"),
            "{seen:?}"
        );
        assert_eq!(seen[1], "shutdown");
        let seen = then_shutdown(&framed("[1,2,3]"));
        assert!(
            seen[0].starts_with("!-32600 null `[1,2,3]` is JSON but not"),
            "{seen:?}"
        );
        let seen = then_shutdown(&framed(r#"{"jsonrpc":"2.0","id":7,"method":3}"#));
        assert!(seen[0].starts_with("!-32600 7 "), "{seen:?}");
        let seen = then_shutdown(&framed(r#"{"jsonrpc":"2.0","method":"a\ud800"}"#));
        assert!(
            seen[0].starts_with("!-32700 null the message is not JSON"),
            "{seen:?}"
        );
        let bad_utf8 = [b"Content-Length: 5\r\n\r\n\"a\xffb\"".as_slice()].concat();
        let seen = then_shutdown(&bad_utf8);
        assert_eq!(
            seen[0],
            "!-32700 null the message is not UTF-8 (from byte 2)"
        );
        assert!(then_shutdown(&framed(""))[0].starts_with("!-32700"));
        for seen in [
            then_shutdown(&framed("{bad}")),
            then_shutdown(&framed("[1,2,3]")),
            then_shutdown(&bad_utf8),
        ] {
            assert_eq!(seen.len(), 2, "{seen:?}");
        }
    }

    #[test]
    fn unusable_headers_are_skipped_up_to_the_next_content_length() {
        for (bad, reason) in [
            (
                b"Content-Type: x\r\n\r\n{}".as_slice(),
                "a header without `Content-Length`",
            ),
            (
                b"Content-Length: abc\r\n\r\n{}",
                "`Content-Length: abc` is not",
            ),
            (
                b"Content-Length: -3\r\n\r\n{}",
                "`Content-Length: -3` is not",
            ),
            (b"Content-Length: \r\n\r\n{}", "`Content-Length: ` is not"),
            (b"hello\r\n\r\n", "`hello` is not a header line"),
            (b"{\"jsonrpc\":\"2.0\"}\r\n", "`{\\\"jsonrpc\\\""),
        ] {
            let seen = then_shutdown(bad);
            assert_eq!(seen.len(), 2, "{seen:?}");
            assert!(
                seen[0].starts_with(&format!("!-32700 null {reason}")),
                "{seen:?}"
            );
            assert_eq!(seen[1], "shutdown");
        }
    }

    #[test]
    fn a_header_inside_a_line_of_noise_is_found() {
        // A body longer than its Content-Length: the rest runs into the next header.
        let input = [
            b"Content-Length: 10\r\n\r\n".as_slice(),
            SHUTDOWN.as_bytes(),
            &framed(SHUTDOWN),
        ]
        .concat();
        let seen = frames(&input, 1000);
        assert_eq!(seen.len(), 3, "{seen:?}");
        assert!(seen[0].starts_with("!-32700 null the message is not JSON"));
        assert!(seen[1].contains("is not a header line"), "{seen:?}");
        assert_eq!(seen[2], "shutdown");
        // A header line in another case, in the middle of noise after a lost frame.
        let input = [
            b"Content-Length: x\r\n\r\nnoise CONTENT-LENGTH: 44\r\n\r\n".as_slice(),
            SHUTDOWN.as_bytes(),
        ]
        .concat();
        let seen = frames(&input, 1000);
        assert_eq!(seen[1..], ["shutdown"], "{seen:?}");
    }

    #[test]
    fn bodies_over_the_limit_are_refused_before_they_arrive() {
        for length in [
            "1001",
            "2000000000",
            "99999999999999",
            "99999999999999999999999",
        ] {
            let header = format!("Content-Length: {length}\r\n\r\n");
            let seen = frames(&[header.as_bytes(), &framed(SHUTDOWN)].concat(), 1000);
            assert_eq!(
                seen[0],
                format!(
                    "!-32700 null a message of {} bytes is over the limit of 1000 bytes \
                     (1000 B); it was skipped",
                    length.parse::<u64>().unwrap_or(u64::MAX)
                )
            );
            assert_eq!(seen[1..], ["shutdown"]);
        }
        // At the limit is fine.
        assert_eq!(frames(&framed(SHUTDOWN), 44), ["shutdown"]);
        assert!(frames(&framed(SHUTDOWN), 43)[0].contains("over the limit"));
        assert_eq!(in_units(MAX_MESSAGE_BYTES), "64 MiB");
    }

    #[test]
    fn a_body_the_client_never_finishes_ends_the_frames() {
        // The client went away: nothing to answer, and nothing was waited for beyond it.
        let input = b"Content-Length: 60000000\r\n\r\n{\"jsonrpc\"";
        assert!(frames(input, MAX_MESSAGE_BYTES).is_empty());
    }

    #[test]
    fn over_long_header_lines_are_skipped() {
        let long = format!("X-{}: y\r\n\r\n", "a".repeat(MAX_HEADER_LINE));
        let seen = then_shutdown(long.as_bytes());
        assert!(seen[0].contains("longer than 8192 bytes"), "{seen:?}");
        assert_eq!(seen[1..], ["shutdown"]);
        let endless = vec![b'x'; 5 * MAX_HEADER_LINE];
        let seen = then_shutdown(&endless);
        assert_eq!(seen.len(), 2, "{seen:?}");
    }

    #[test]
    fn the_end_of_input_anywhere_ends_the_frames() {
        let full = framed(SHUTDOWN);
        for cut in 0..full.len() {
            assert!(frames(&full[..cut], 1000).is_empty(), "cut at {cut}");
        }
        assert!(frames(b"Content-Length: x\r\n\r\nContent-Len", 1000).len() == 1);
    }

    #[test]
    fn the_scan_matches_in_any_case_across_partial_matches() {
        assert_eq!(find_content_length(b"ccontent-length:"), Some(1));
        assert_eq!(
            find_content_length(b"content-lencontent-LENGTH: 3"),
            Some(11)
        );
        assert_eq!(find_content_length(b"content-length"), None);
        assert!(is_token(b"Content-Type") && !is_token(b"a b") && !is_token(b""));
    }
}
