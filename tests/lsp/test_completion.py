"""Completion: concepts with signatures, builtins, classes, labels, holes, keywords."""

from __future__ import annotations

import pytest
from conftest import open_document
from lsprotocol import types

pytestmark = pytest.mark.asyncio

PROGRAM = """\
domain {
    objects  car, person
    terrains sidewalk, road
}
preference p -> {safe, unsafe} {
    safe when is_on(sidewalk) and is_far_away_from(person, ?d_person)
    safe when \n}
"""


async def complete(client, path, position) -> list[types.CompletionItem]:
    result = await client.text_document_completion_async(
        types.CompletionParams(
            text_document=types.TextDocumentIdentifier(uri=path.as_uri()),
            position=position,
        )
    )
    return result.items if isinstance(result, types.CompletionList) else result


async def test_lists_concepts_builtins_classes_labels_holes_and_keywords(client, tmp_path):
    path = tmp_path / "c.syn"
    await open_document(client, path, PROGRAM)
    items = await complete(client, path, types.Position(line=6, character=14))
    by_label = {i.label: i for i in items}
    for wanted in ["is_on", "is_inclined", "distance_to", "slope", "car", "sidewalk",
                   "safe", "unsafe", "?d_person", "and", "not", "otherwise"]:
        assert wanted in by_label, f"{wanted} not offered"
    concept = by_label["is_far_away_from"]
    assert concept.kind == types.CompletionItemKind.Function
    assert concept.detail == "concept is_far_away_from(o: object, alpha: meters) -> bool"
    assert concept.documentation.kind == types.MarkupKind.Markdown
    assert by_label["person"].detail == "object"
    assert by_label["road"].detail == "terrain"
    assert by_label["?d_person"].detail == "?d_person: meters"


async def test_after_a_question_mark_only_holes_replace_the_partial_word(client, tmp_path):
    path = tmp_path / "c.syn"
    text = PROGRAM.replace("safe when \n", "safe when distance_to(car) > ?d_\n")
    await open_document(client, path, text)
    at = types.Position(line=6, character=len("    safe when distance_to(car) > ?d_"))
    items = await complete(client, path, at)
    assert [i.label for i in items] == ["?d_person"]
    edit = items[0].text_edit
    assert edit.new_text == "?d_person"
    assert edit.range.start.character == len("    safe when distance_to(car) > ")
    assert edit.range.end == at


async def test_completes_at_the_end_of_a_half_typed_file(client, tmp_path):
    path = tmp_path / "half.syn"
    text = PROGRAM.replace("safe when \n}\n", "safe when is_on(")
    diagnostics = await open_document(client, path, text)
    assert diagnostics, "a half-typed file has a syntax error"
    at = types.Position(line=6, character=len("    safe when is_on("))
    labels = {i.label for i in await complete(client, path, at)}
    assert {"sidewalk", "road", "safe", "is_on"} <= labels


async def test_plain_documentation_for_clients_without_markdown(bare_client, tmp_path):
    path = tmp_path / "c.syn"
    await open_document(bare_client, path, PROGRAM)
    items = await complete(bare_client, path, types.Position(line=6, character=14))
    is_on = next(i for i in items if i.label == "is_on")
    assert isinstance(is_on.documentation, str)
    assert "terrain at the pixel" in is_on.documentation
