"""Drives the real `synapse lsp` binary through pytest-lsp's client.

The binary is `$SYNAPSE_BIN` when set; otherwise it is built with `cargo build` and
taken from the crate's target directory. Every test gets a fresh server process.
"""

from __future__ import annotations

import asyncio
import os
import pathlib
import subprocess
import urllib.parse

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient, client_capabilities

REPO = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"
PRELUDE_SOURCE = REPO / "stdlib" / "prelude.syn"


def synapse_bin() -> str:
    configured = os.environ.get("SYNAPSE_BIN")
    if configured:
        return configured
    subprocess.run(
        ["cargo", "build", "--quiet", "--bin", "synapse"], cwd=REPO, check=True
    )
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    if not target.is_absolute():
        target = REPO / target
    return str(target / "debug" / "synapse")


SYNAPSE = synapse_bin()
# A server that stops answering fails the test instead of hanging it.
TIMEOUT = 10
SERVER = ClientServerConfig(server_command=[SYNAPSE, "lsp"])


class DiagnosticsLog:
    """Every diagnostics notification of a session, in order of arrival.

    The server re-publishes every open document when one changes (any may import it),
    so a test waits for the notification *about its document* rather than the next
    one. Re-arming happens inside the notification's own callback, so none is missed
    however many arrive together.
    """

    METHOD = "textDocument/publishDiagnostics"

    def __init__(self, client: LanguageClient):
        self.client = client
        self.received: list[types.PublishDiagnosticsParams] = []
        self.arrived = asyncio.Event()
        self._arm()

    def _arm(self):
        self.client.protocol.wait_for_notification(self.METHOD, self._record)

    def _record(self, params):
        self.received.append(params)
        self._arm()
        self.arrived.set()

    def mark(self) -> int:
        return len(self.received)

    async def wait(self, since: int, uri: str, version: int | None = None):
        """The first notification after `since` about `uri` (at `version`, if given)."""

        async def first():
            while True:
                for params in self.received[since:]:
                    if params.uri == uri and (version is None or params.version == version):
                        return params
                self.arrived.clear()
                await self.arrived.wait()

        return await asyncio.wait_for(first(), TIMEOUT)


async def start_session(client: LanguageClient, capabilities: types.ClientCapabilities):
    client.diagnostics_log = DiagnosticsLog(client)
    await client.initialize_session(types.InitializeParams(capabilities=capabilities))


@pytest_lsp.fixture(config=SERVER)
async def client(lsp_client: LanguageClient):
    """A session as VS Code would open it (markdown, nested symbols, related info)."""
    await start_session(lsp_client, client_capabilities("visual-studio-code"))
    yield
    await lsp_client.shutdown_session()


@pytest_lsp.fixture(config=SERVER)
async def bare_client(lsp_client: LanguageClient):
    """A client that declares no capabilities at all: plain text, flat symbols."""
    await start_session(lsp_client, types.ClientCapabilities())
    yield
    await lsp_client.shutdown_session()


async def open_document(
    client: LanguageClient, path: pathlib.Path, text: str
) -> list[types.Diagnostic]:
    """Opens `text` as the (unsaved) content of `path`; returns its diagnostics."""
    uri = path.as_uri()
    since = client.diagnostics_log.mark()
    client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(
                uri=uri, language_id="synapse", version=1, text=text
            )
        )
    )
    params = await client.diagnostics_log.wait(since, uri, version=1)
    return list(params.diagnostics)


async def change_document(
    client: LanguageClient, path: pathlib.Path, version: int, text: str
) -> list[types.Diagnostic]:
    """Replaces the whole text of an open document; returns its new diagnostics."""
    uri = path.as_uri()
    since = client.diagnostics_log.mark()
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
        )
    )
    params = await client.diagnostics_log.wait(since, uri, version=version)
    return list(params.diagnostics)


def position_of(text: str, needle: str, nth: int = 0, delta: int = 0) -> types.Position:
    """The LSP position (UTF-16 columns) of the nth occurrence of `needle`, plus delta."""
    at = -1
    for _ in range(nth + 1):
        at = text.index(needle, at + 1)
    at += delta
    line = text.count("\n", 0, at)
    line_start = text.rfind("\n", 0, at) + 1
    column = len(text[line_start:at].encode("utf-16-le")) // 2
    return types.Position(line=line, character=column)


def path_of(uri: str) -> pathlib.Path:
    """The path a `file:` URI names."""
    parsed = urllib.parse.urlparse(uri)
    assert parsed.scheme == "file", uri
    return pathlib.Path(urllib.parse.unquote(parsed.path))


def codes(diagnostics: list[types.Diagnostic]) -> list[str]:
    return [str(d.code) for d in diagnostics]


@pytest.fixture
def parking() -> str:
    return (EXAMPLES / "parking.syn").read_text()
