//! A minimal HTTP/1.1 client for one JSON POST, over `std::net::TcpStream`.
//!
//! Takes an `http://host[:port]/path` URL, headers and a body, and produces the response
//! body of a 2xx answer. It speaks only plain HTTP: `https://` endpoints are refused with a
//! hint to put a local proxy in front (the crate has no TLS stack). It sends
//! `Connection: close` and reads until the body is complete (by `Content-Length`, the
//! chunked terminator, or end of stream). The timeout bounds the whole request (connect,
//! send, receive), and a response may be at most [`MAX_RESPONSE_BYTES`] (16 MiB): an
//! endpoint that sends slowly or without end is an error, not a hang. It exists so that
//! the LLM backend needs no HTTP dependency; it is not a general client (no redirects, no
//! keep-alive).

use std::io::{Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::{Duration, Instant};

use super::error::NlError;

/// The parts of an `http://` URL.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HttpUrl {
    pub host: String,
    pub port: u16,
    pub path: String,
}

pub fn parse_url(url: &str) -> Result<HttpUrl, NlError> {
    if url.starts_with("https://") {
        return Err(NlError::Config(format!(
            "`{url}` uses https, which the built-in client does not speak; run a local \
             plain-http proxy (e.g. on 127.0.0.1) in front of the endpoint"
        )));
    }
    let rest = url
        .strip_prefix("http://")
        .ok_or_else(|| NlError::Config(format!("`{url}` is not an http:// URL")))?;
    let (authority, path) = match rest.find('/') {
        Some(i) => (&rest[..i], &rest[i..]),
        None => (rest, "/"),
    };
    let (host, port) = match authority.rsplit_once(':') {
        Some((h, p)) => {
            let port = p
                .parse::<u16>()
                .map_err(|_| NlError::Config(format!("bad port in `{url}`")))?;
            (h, port)
        }
        None => (authority, 80),
    };
    if host.is_empty() {
        return Err(NlError::Config(format!("no host in `{url}`")));
    }
    Ok(HttpUrl {
        host: host.to_string(),
        port,
        path: path.to_string(),
    })
}

/// The most a response may hold, headers included. A chat completion is a few kilobytes;
/// the cap bounds what an endpoint that never stops sending can make synapse hold.
pub const MAX_RESPONSE_BYTES: usize = 16 << 20;

/// POSTs `body` (JSON) to `url` and returns the response body. `timeout` bounds the whole
/// request: connecting, sending and receiving together, however slowly the server sends.
pub fn post_json(
    url: &str,
    headers: &[(String, String)],
    body: &str,
    timeout: Duration,
) -> Result<String, NlError> {
    let url = parse_url(url)?;
    let deadline = Deadline::after(timeout);
    let place = format!("{}:{}", url.host, url.port);
    let failed = |e: std::io::Error| {
        if deadline.passed() || is_timeout(&e) {
            NlError::Transport(format!(
                "{place}: no complete answer within {} s, the time limit of a request",
                timeout.as_secs_f64()
            ))
        } else {
            NlError::Transport(format!("{place}: {e}"))
        }
    };
    // Name resolution is the one step the deadline cannot bound (the standard library
    // offers no timeout for it); endpoints are usually given as addresses.
    let addr = (url.host.as_str(), url.port)
        .to_socket_addrs()
        .map_err(failed)?
        .next()
        .ok_or_else(|| NlError::Transport(format!("cannot resolve `{}`", url.host)))?;
    let mut stream = match deadline.remaining().map_err(failed)? {
        Some(left) => TcpStream::connect_timeout(&addr, left),
        None => TcpStream::connect(addr),
    }
    .map_err(failed)?;
    let mut request = format!(
        "POST {} HTTP/1.1\r\nHost: {}:{}\r\nContent-Type: application/json\r\n\
         Accept: application/json\r\nContent-Length: {}\r\nConnection: close\r\n",
        url.path,
        url.host,
        url.port,
        body.len()
    );
    for (name, value) in headers {
        request.push_str(&format!("{name}: {value}\r\n"));
    }
    request.push_str("\r\n");
    request.push_str(body);
    send_all(&mut stream, request.as_bytes(), &deadline).map_err(failed)?;
    let raw = match read_response(&mut stream, &deadline, MAX_RESPONSE_BYTES).map_err(failed)? {
        Some(raw) => raw,
        None => {
            return Err(NlError::Transport(format!(
                "{place}: the answer is larger than {} MiB; stopped reading it (a chat \
                 completion is a few kilobytes)",
                MAX_RESPONSE_BYTES >> 20
            )))
        }
    };
    let (status, body) = parse_response(&raw)?;
    if !(200..300).contains(&status) {
        let excerpt: String = body.chars().take(300).collect();
        return Err(NlError::Transport(format!("HTTP {status}: {excerpt}")));
    }
    Ok(body)
}

/// When a request must be over; `None` for a timeout too large to represent (no limit).
struct Deadline(Option<Instant>);

impl Deadline {
    fn after(timeout: Duration) -> Self {
        Deadline(Instant::now().checked_add(timeout))
    }

    /// The time left (`None`: unlimited); a `TimedOut` error once there is none.
    fn remaining(&self) -> std::io::Result<Option<Duration>> {
        let Some(end) = self.0 else {
            return Ok(None);
        };
        let left = end.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(std::io::ErrorKind::TimedOut.into());
        }
        Ok(Some(left))
    }

    fn passed(&self) -> bool {
        self.0.is_some_and(|end| Instant::now() >= end)
    }
}

/// A socket timeout that expired: `WouldBlock` on Unix, `TimedOut` on Windows.
fn is_timeout(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::TimedOut | std::io::ErrorKind::WouldBlock
    )
}

/// Writes all of `bytes`, each write limited to the time the request has left (a socket
/// timeout alone would restart with every write the server accepts).
fn send_all(stream: &mut TcpStream, mut bytes: &[u8], deadline: &Deadline) -> std::io::Result<()> {
    while !bytes.is_empty() {
        stream.set_write_timeout(deadline.remaining()?)?;
        match stream.write(bytes) {
            Ok(0) => return Err(std::io::ErrorKind::WriteZero.into()),
            Ok(n) => bytes = &bytes[n..],
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// Reads until the response is complete: end of stream, or earlier when the headers'
/// `Content-Length` or the chunked terminator says so (a server may ignore
/// `Connection: close` and keep the socket open). Each read is limited to the time the
/// request has left. `None` when the response would be larger than `limit` bytes.
fn read_response(
    stream: &mut TcpStream,
    deadline: &Deadline,
    limit: usize,
) -> std::io::Result<Option<Vec<u8>>> {
    let mut raw = Vec::new();
    let mut framing = None;
    let mut buf = [0u8; 8192];
    loop {
        stream.set_read_timeout(deadline.remaining()?)?;
        let n = match stream.read(&mut buf) {
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if n == 0 {
            return Ok(Some(raw));
        }
        if raw.len() + n > limit {
            return Ok(None);
        }
        // The end of the headers may straddle two reads: search from 3 bytes back.
        let searched_from = raw.len().saturating_sub(3);
        raw.extend_from_slice(&buf[..n]);
        if framing.is_none() {
            framing = find_head_end(&raw[searched_from..])
                .map(|end| searched_from + end)
                .map(|end| (end, framing_of(&raw[..end])));
        }
        match framing {
            Some((end, Framing::Length(length))) => {
                if end.saturating_add(length) > limit {
                    return Ok(None);
                }
                if raw.len() >= end + length {
                    return Ok(Some(raw));
                }
            }
            Some((_, Framing::Chunked)) if raw.ends_with(b"0\r\n\r\n") => return Ok(Some(raw)),
            _ => {}
        }
    }
}

/// How the body's end is known.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Framing {
    Length(usize),
    Chunked,
    /// Neither: the body ends with the stream.
    Close,
}

/// Where the body starts: just after the first `\r\n\r\n`.
fn find_head_end(raw: &[u8]) -> Option<usize> {
    raw.windows(4)
        .position(|w| w == b"\r\n\r\n")
        .map(|at| at + 4)
}

fn framing_of(head: &[u8]) -> Framing {
    let head = String::from_utf8_lossy(head).to_ascii_lowercase();
    for line in head.lines() {
        if let Some(v) = line.strip_prefix("content-length:") {
            // A length too large to hold is as good as over the limit.
            return Framing::Length(v.trim().parse::<usize>().unwrap_or(usize::MAX));
        }
        if line.starts_with("transfer-encoding:") && line.contains("chunked") {
            return Framing::Chunked;
        }
    }
    Framing::Close
}

/// Splits a raw response into its status code and decoded body.
pub fn parse_response(raw: &[u8]) -> Result<(u16, String), NlError> {
    let bad = |why: &str| NlError::Transport(format!("malformed HTTP response: {why}"));
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .ok_or_else(|| bad("no end of headers"))?;
    let head = String::from_utf8_lossy(&raw[..split]);
    let body = &raw[split + 4..];
    let mut lines = head.lines();
    let status = lines
        .next()
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|s| s.parse::<u16>().ok())
        .ok_or_else(|| bad("no status line"))?;
    let mut chunked = false;
    let mut length = None;
    for line in lines {
        if let Some((name, value)) = line.split_once(':') {
            let name = name.trim().to_ascii_lowercase();
            let value = value.trim();
            if name == "transfer-encoding" && value.to_ascii_lowercase().contains("chunked") {
                chunked = true;
            } else if name == "content-length" {
                length = value.parse::<usize>().ok();
            }
        }
    }
    let body = if chunked {
        dechunk(body).ok_or_else(|| bad("bad chunked body"))?
    } else {
        match length {
            Some(n) if n <= body.len() => body[..n].to_vec(),
            _ => body.to_vec(),
        }
    };
    Ok((status, String::from_utf8_lossy(&body).into_owned()))
}

fn dechunk(mut body: &[u8]) -> Option<Vec<u8>> {
    let mut out = Vec::new();
    loop {
        let line_end = body.windows(2).position(|w| w == b"\r\n")?;
        let size_text = std::str::from_utf8(&body[..line_end]).ok()?;
        let size_text = size_text.split(';').next()?.trim();
        let size = usize::from_str_radix(size_text, 16).ok()?;
        body = &body[line_end + 2..];
        if size == 0 {
            return Some(out);
        }
        if body.len() < size {
            return None;
        }
        out.extend_from_slice(&body[..size]);
        body = body.get(size + 2..).unwrap_or(&[]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls() {
        assert_eq!(
            parse_url("http://127.0.0.1:8080/v1/chat/completions").unwrap(),
            HttpUrl {
                host: "127.0.0.1".into(),
                port: 8080,
                path: "/v1/chat/completions".into()
            }
        );
        assert_eq!(parse_url("http://example.org").unwrap().port, 80);
        assert!(matches!(
            parse_url("https://api.example.org/v1"),
            Err(NlError::Config(_))
        ));
        assert!(parse_url("ftp://x").is_err());
    }

    #[test]
    fn responses() {
        let raw = b"HTTP/1.1 200 OK\r\nContent-Length: 2\r\n\r\n{}xx";
        assert_eq!(parse_response(raw).unwrap(), (200, "{}".to_string()));
        let raw = b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n3\r\nabc\r\n2\r\nde\r\n0\r\n\r\n";
        assert_eq!(parse_response(raw).unwrap(), (200, "abcde".to_string()));
        assert!(parse_response(b"garbage").is_err());
        let head = b"HTTP/1.1 200 OK\r\nContent-Length: 2\r\n\r\n";
        assert_eq!(find_head_end(head), Some(head.len()));
        assert_eq!(framing_of(head), Framing::Length(2));
        assert_eq!(
            framing_of(b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n"),
            Framing::Chunked
        );
        assert_eq!(
            framing_of(b"HTTP/1.1 200 OK\r\nContent-Length: 99999999999999999999999\r\n"),
            Framing::Length(usize::MAX)
        );
        assert_eq!(framing_of(b"HTTP/1.1 200 OK\r\n\r\n"), Framing::Close);
    }
}
