"""Formatting: the canonical text of `synapse fmt`, and no edit for broken text."""

from __future__ import annotations

import subprocess

import pytest
from conftest import EXAMPLES, SYNAPSE, open_document
from lsprotocol import types

pytestmark = pytest.mark.asyncio

MESSY = """\
domain { objects car , person terrains   road }
/// Keep clear.
preference p->{a,b}{
  a when distance_to(car)>2 and   not is_on(road) // why
      b otherwise }
"""


async def format_document(client, path) -> list[types.TextEdit] | None:
    return await client.text_document_formatting_async(
        types.DocumentFormattingParams(
            text_document=types.TextDocumentIdentifier(uri=path.as_uri()),
            options=types.FormattingOptions(tab_size=4, insert_spaces=True),
        )
    )


def apply(text: str, edits: list[types.TextEdit]) -> str:
    # The server answers with one edit over the whole text.
    (edit,) = edits
    assert edit.range.start == types.Position(line=0, character=0)
    lines = text.split("\n")
    assert edit.range.end.line == len(lines) - 1
    assert edit.range.end.character == len(lines[-1])
    return edit.new_text


async def test_formatting_gives_the_text_synapse_fmt_writes(client, tmp_path):
    path = tmp_path / "messy.syn"
    # `synapse fmt` rewrites a saved copy; the server formats the unsaved text.
    copy = tmp_path / "copy.syn"
    copy.write_text(MESSY)
    subprocess.run([SYNAPSE, "fmt", str(copy)], check=True)
    await open_document(client, path, MESSY)
    edits = await format_document(client, path)
    assert apply(MESSY, edits) == copy.read_text()
    assert "// why" in copy.read_text()


async def test_canonical_text_needs_no_edit(client, parking):
    path = EXAMPLES / "parking.syn"
    await open_document(client, path, parking)
    assert await format_document(client, path) == []


async def test_no_edit_when_the_text_has_syntax_errors(client, tmp_path):
    path = tmp_path / "broken.syn"
    await open_document(client, path, "preference p -> {a} {\n  a when (x\n")
    assert await format_document(client, path) is None
