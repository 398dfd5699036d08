"""The wire protocol with a hand-written client: what pytest-lsp's client always does
right (it sends `initialized`, it says `exit`) is done wrong here on purpose."""

from __future__ import annotations

import json
import subprocess
import threading

from conftest import SYNAPSE, TIMEOUT


class RawClient:
    """JSON-RPC over the server's stdin/stdout, one blocking message at a time.

    A server that stops answering is killed after a while, which ends its output and
    fails the test instead of hanging it.
    """

    def __init__(self):
        self.server = subprocess.Popen(
            [SYNAPSE, "lsp"], stdin=subprocess.PIPE, stdout=subprocess.PIPE
        )
        self.watchdog = threading.Timer(3 * TIMEOUT, self.server.kill)
        self.watchdog.start()

    def wait(self) -> int:
        code = self.server.wait(timeout=TIMEOUT)
        self.watchdog.cancel()
        return code

    def send(self, message: dict):
        body = json.dumps({"jsonrpc": "2.0", **message}).encode()
        self.server.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.server.stdin.flush()

    def receive(self) -> dict:
        length = 0
        while (line := self.server.stdout.readline()) not in (b"\r\n", b""):
            name, _, value = line.decode().partition(":")
            if name.lower() == "content-length":
                length = int(value)
        assert length, "the server closed its output"
        return json.loads(self.server.stdout.read(length))

    def initialize(self) -> dict:
        self.send({"id": 0, "method": "initialize", "params": {"capabilities": {}}})
        return self.receive()


def test_a_client_that_never_sends_initialized_is_still_served(tmp_path):
    client = RawClient()
    answer = client.initialize()
    assert answer["result"]["serverInfo"]["name"] == "synapse"
    uri = (tmp_path / "a.syn").as_uri()
    item = {"uri": uri, "languageId": "synapse", "version": 1, "text": "concept a = b\n"}
    client.send({"method": "textDocument/didOpen", "params": {"textDocument": item}})
    published = client.receive()
    assert published["method"] == "textDocument/publishDiagnostics"
    assert [d["code"] for d in published["params"]["diagnostics"]] == ["E0201"]
    client.send({"id": 1, "method": "shutdown"})
    assert client.receive() == {"jsonrpc": "2.0", "id": 1, "result": None}
    client.send({"method": "exit"})
    assert client.wait() == 0


def test_the_server_ends_when_the_client_goes_away():
    client = RawClient()
    client.initialize()
    client.server.stdin.close()
    assert client.wait() == 1


def test_invalid_parameters_get_an_error_answer_and_the_session_goes_on(tmp_path):
    client = RawClient()
    client.initialize()
    client.send({"id": 1, "method": "textDocument/hover", "params": {"position": "nowhere"}})
    error = client.receive()["error"]
    assert error["code"] == -32602 and "invalid parameters" in error["message"]
    client.send({"id": 2, "method": "textDocument/formatting", "params": {
        "textDocument": {"uri": (tmp_path / "never-opened.syn").as_uri()},
        "options": {"tabSize": 4, "insertSpaces": True},
    }})
    assert client.receive()["result"] is None
    client.send({"id": 3, "method": "shutdown"})
    client.receive()
    client.send({"method": "exit"})
    assert client.wait() == 0


def test_bytes_that_are_not_a_message_get_an_error_and_the_session_goes_on(tmp_path):
    """The raw-framing cases are all in tests/lsp_framing.rs; this is one of them as a
    Python client sees it."""
    client = RawClient()
    client.initialize()
    client.server.stdin.write(b"Content-Length: 5\r\n\r\n{bad}")
    client.server.stdin.flush()
    error = client.receive()
    assert error["id"] is None and error["error"]["code"] == -32700
    client.server.stdin.write(b"Content-Length: 99999999999999\r\n\r\n")
    client.server.stdin.flush()
    assert "over the limit" in client.receive()["error"]["message"]
    client.send({"id": 1, "method": "shutdown"})
    assert client.receive() == {"jsonrpc": "2.0", "id": 1, "result": None}
    client.send({"method": "exit"})
    assert client.wait() == 0
