"""Half-typed and garbled text: diagnostics always arrive, no request ever fails."""

from __future__ import annotations

import random

import pytest
from conftest import EXAMPLES, change_document, open_document
from lsprotocol import types

pytestmark = pytest.mark.asyncio


async def ask_everything(client, path, position):
    """Every position-based request and the whole-document ones; none may fail."""
    document = types.TextDocumentIdentifier(uri=path.as_uri())
    await client.text_document_hover_async(
        types.HoverParams(text_document=document, position=position)
    )
    await client.text_document_definition_async(
        types.DefinitionParams(text_document=document, position=position)
    )
    await client.text_document_completion_async(
        types.CompletionParams(text_document=document, position=position)
    )
    await client.text_document_document_symbol_async(
        types.DocumentSymbolParams(text_document=document)
    )
    await client.text_document_formatting_async(
        types.DocumentFormattingParams(
            text_document=document,
            options=types.FormattingOptions(tab_size=4, insert_spaces=True),
        )
    )


def end_of(text: str) -> types.Position:
    lines = text.split("\n")
    return types.Position(
        line=len(lines) - 1, character=len(lines[-1].encode("utf-16-le")) // 2
    )


async def test_a_half_typed_file_gets_diagnostics_and_answers(client, tmp_path):
    path = tmp_path / "half.syn"
    text = "domain { objects car }\npreference p -> {a, b} {\n    a when distance_to(ca"
    diagnostics = await open_document(client, path, text)
    assert [d.code for d in diagnostics] == ["E0105"]
    await ask_everything(client, path, end_of(text))
    hover = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=path.as_uri()),
            position=types.Position(line=2, character=14),
        )
    )
    # Even though the definition is unfinished, the call in it is known.
    assert "builtin distance_to" in hover.contents.value


@pytest.mark.parametrize("example", ["parking.syn", "contingency.syn", "dropoff_sketch.syn"])
async def test_typing_an_example_character_by_character(client, tmp_path, example):
    """Every prefix of an example, as if typed (in steps, to keep the test quick)."""
    full = (EXAMPLES / example).read_text()
    path = tmp_path / example
    await open_document(client, path, "")
    version = 1
    for end in list(range(0, len(full), 9)) + [len(full)]:
        version += 1
        text = full[:end]
        await change_document(client, path, version, text)
        await ask_everything(client, path, end_of(text))
    # The whole example checks clean again at the end.
    assert [d.code for d in client.diagnostics[path.as_uri()] if d.severity == 1] == []


async def test_garbled_text_never_breaks_the_server(client, tmp_path):
    pieces = ["(", ")", "{", "}", "?", "?d", " in ", "..", "0.5 m", "1e400", "\U0001F697",
              "é", "\r\n", "\n", "\r", '"', "//", "///", "and", "or", "not", "when",
              "otherwise", "concept", "preference", "domain", "objects", "learned",
              "from", "->", ":", ",", "=", "==", "is_on", "distance_to", "x", "-", "/"]
    rng = random.Random(8)
    path = tmp_path / "garbled.syn"
    await open_document(client, path, "")
    for version in range(2, 80):
        text = "".join(rng.choice(pieces) for _ in range(rng.randint(1, 60)))
        await change_document(client, path, version, text)
        lines = text.split("\n")
        line = rng.randrange(len(lines) + 1)
        position = types.Position(line=line, character=rng.randint(0, 80))
        await ask_everything(client, path, position)


async def test_unknown_requests_and_documents_get_answers(client, tmp_path):
    with pytest.raises(Exception, match="not supported"):
        await client.protocol.send_request_async("textDocument/noSuchThing", {})
    unopened = types.TextDocumentIdentifier(uri=(tmp_path / "never-opened.syn").as_uri())
    hover = await client.text_document_hover_async(
        types.HoverParams(text_document=unopened, position=types.Position(line=0, character=0))
    )
    assert hover is None
    # Still serving.
    assert await open_document(client, tmp_path / "ok.syn", "concept ok = true\n") == []
