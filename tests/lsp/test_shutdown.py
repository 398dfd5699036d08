"""Shutdown and exit, in the order the protocol asks for and out of it."""

from __future__ import annotations

import asyncio

import pytest
from conftest import SERVER
from lsprotocol import types

pytestmark = pytest.mark.asyncio


async def started():
    client = await SERVER.start()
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
