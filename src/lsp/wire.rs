//! The server's end of the connection: messages in from a byte stream, messages out to
//! another.
//!
//! Takes the client's bytes (stdin) and the stream to answer on (stdout) and produces the
//! valid [`Message`]s, in order, for the server loop. Whatever [`framing`](super::framing)
//! cannot read as a message is answered here with a JSON-RPC error whose `id` is `null`
//! (or the message's own, when it has a readable one), logged on stderr, and skipped: a
//! bad message never ends the session. Reading and answering happen on the server's own
//! thread, so the client can never get more than one message ahead of the server.

use std::io::{BufRead, Write};

use lsp_server::Message;
use serde_json::json;

use super::framing::{Frame, FrameReader, Invalid};

pub struct Wire<'a> {
    frames: FrameReader<Box<dyn BufRead + 'a>>,
    output: Box<dyn Write + 'a>,
}

impl<'a> Wire<'a> {
    pub fn new(input: impl BufRead + 'a, output: impl Write + 'a) -> Self {
        Wire::from_frames(FrameReader::new(Box::new(input)), output)
    }

    /// A wire over an already configured reader (tests use small body limits).
    pub fn from_frames(
        frames: FrameReader<Box<dyn BufRead + 'a>>,
        output: impl Write + 'a,
    ) -> Self {
        Wire {
            frames,
            output: Box::new(output),
        }
    }

    /// The next valid message; `None` when the client closed its end. An error only when
    /// the streams themselves fail.
    pub fn receive(&mut self) -> Result<Option<Message>, String> {
        loop {
            match self.frames.next_frame() {
                Ok(Some(Frame::Message(message))) => return Ok(Some(message)),
                Ok(Some(Frame::Invalid(invalid))) => self.refuse(&invalid)?,
                Ok(None) => return Ok(None),
                Err(e) => return Err(format!("the connection failed: {e}")),
            }
        }
    }

    pub fn send(&mut self, message: impl Into<Message>) -> Result<(), String> {
        message.into().write(&mut self.output).map_err(|_| closed())
    }

    /// Logs what was wrong and answers with a JSON-RPC error. `lsp_server`'s `Response`
    /// cannot carry the `null` id the protocol asks for here, so the answer is framed
    /// directly.
    fn refuse(&mut self, invalid: &Invalid) -> Result<(), String> {
        eprintln!("synapse lsp: {}", invalid.reason);
        let body = json!({
            "jsonrpc": "2.0",
            "id": invalid.id,
            "error": {"code": invalid.code, "message": invalid.reason},
        })
        .to_string();
        write!(self.output, "Content-Length: {}\r\n\r\n{body}", body.len())
            .and_then(|()| self.output.flush())
            .map_err(|_| closed())
    }
}

fn closed() -> String {
    "the connection to the client closed".to_string()
}
