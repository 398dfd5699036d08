"""Shutdown and exit, in the order the protocol asks for and out of it."""

from __future__ import annotations

import asyncio

import pytest
from conftest import SERVER, SYNAPSE
from pytest_lsp import ClientServerConfig
from lsprotocol import types

pytestmark = pytest.mark.asyncio


async def started(config: ClientServerConfig = SERVER):
    client = await config.start()
    params = types.InitializeParams(capabilities=types.ClientCapabilities())
    await client.initialize_session(params)
    return client


async def test_shutdown_then_exit_ends_the_process_successfully(tmp_path):
    client = await started()
    await client.shutdown_async(None)
    # After shutdown every request is refused.
    with pytest.raises(Exception, match="shutting down"):
        await client.text_document_hover_async(
            types.HoverParams(
                text_document=types.TextDocumentIdentifier(uri=(tmp_path / "a.syn").as_uri()),
                position=types.Position(line=0, character=0),
            )
        )
    client.exit(None)
    code = await asyncio.wait_for(client._server.wait(), timeout=10)
    await client.stop()
    assert code == 0


async def test_exit_without_shutdown_is_an_error_exit():
    client = await started()
    client.exit(None)
    code = await asyncio.wait_for(client._server.wait(), timeout=10)
    await client.stop()
    assert code == 1


async def test_the_stdio_flag_vscode_passes_is_accepted():
    # vscode-languageclient's stdio transport appends `--stdio` to the command.
    client = await started(ClientServerConfig(server_command=[SYNAPSE, "lsp", "--stdio"]))
    await client.shutdown_session()
    code = await asyncio.wait_for(client._server.wait(), timeout=10)
    await client.stop()
    assert code == 0
