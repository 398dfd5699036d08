#!/usr/bin/env python3
"""A stand-in for `synapse lsp` in the Neovim attach test: speaks just enough LSP
over stdio to initialize, answers every `textDocument/didOpen` with one diagnostic
carrying a synapse-style code, and exits on `exit`. It does not parse `.syn`."""

import json
import sys


def read_message():
    length = None
    while True:
        line = sys.stdin.buffer.readline()
        if not line:
            return None
        line = line.strip()
        if not line:
            break
        name, _, value = line.decode("ascii").partition(":")
        if name.lower() == "content-length":
            length = int(value)
    if length is None:
        return None
    return json.loads(sys.stdin.buffer.read(length))


def send(message):
    body = json.dumps(message).encode("utf-8")
    sys.stdout.buffer.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
    sys.stdout.buffer.flush()


def main():
    while True:
        message = read_message()
        if message is None or message.get("method") == "exit":
            return
        method = message.get("method")
        if method == "initialize":
            send({"jsonrpc": "2.0", "id": message["id"],
                  "result": {"capabilities": {"textDocumentSync": 1},
                             "serverInfo": {"name": "fake-synapse"}}})
        elif method == "shutdown":
            send({"jsonrpc": "2.0", "id": message["id"], "result": None})
        elif method == "textDocument/didOpen":
            uri = message["params"]["textDocument"]["uri"]
            send({"jsonrpc": "2.0", "method": "textDocument/publishDiagnostics",
                  "params": {"uri": uri, "diagnostics": [{
                      "range": {"start": {"line": 0, "character": 0},
                                "end": {"line": 0, "character": 3}},
                      "severity": 1, "code": "E0000", "source": "synapse",
                      "message": "fake diagnostic from the test server"}]}})
        elif "id" in message:
            send({"jsonrpc": "2.0", "id": message["id"], "result": None})


if __name__ == "__main__":
    main()
