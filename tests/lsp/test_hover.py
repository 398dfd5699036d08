"""Hover: signatures and doc comments, holes' learned values, expressions' types."""

from __future__ import annotations

import pytest
from conftest import EXAMPLES, open_document, position_of
from lsprotocol import types

pytestmark = pytest.mark.asyncio


async def hover(client, path, position) -> types.Hover | None:
    return await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=path.as_uri()),
            position=position,
        )
    )


async def test_hover_on_a_concept_call_shows_signature_and_doc(client, parking):
    path = EXAMPLES / "parking.syn"
    await open_document(client, path, parking)
    at = position_of(parking, "is_far_away_from", delta=3)
    result = await hover(client, path, at)
    assert result.contents.kind == types.MarkupKind.Markdown
    text = result.contents.value
    assert "concept is_far_away_from(o: object, alpha: meters) -> bool" in text
    assert "far enough, according to `alpha`" in text  # the prelude's doc comment
    assert "<stdlib>/prelude.syn" in text
    # The range is the name, not the whole call.
    start = position_of(parking, "is_far_away_from")
    assert result.range.start == start
    assert result.range.end.character == start.character + len("is_far_away_from")


async def test_hover_on_a_builtin_and_a_class(client, parking):
    path = EXAMPLES / "parking.syn"
    await open_document(client, path, parking)
    builtin = await hover(client, path, position_of(parking, "distance_to(car)"))
    assert "builtin distance_to(c: object | terrain) -> meters" in builtin.contents.value
    cls = await hover(client, path, position_of(parking, "(car,", delta=1))
    assert "car: object" in cls.contents.value


async def test_hover_on_a_learned_hole_shows_value_interval_and_source(client, tmp_path):
    text = (
        "domain { objects person }\n"
        "preference p -> {a, b} {\n"
        "    a when is_far_away_from(person, ?d_person)\n"
        "    b otherwise\n"
        "}\n"
        'learned from "demos/p.toml" { ?d_person = 2.15 m optimal 1.9 .. 2.4 }\n'
    )
    path = tmp_path / "learned.syn"
    assert await open_document(client, path, text) == []
    for at in (position_of(text, "?d_person", delta=2), position_of(text, "?d_person", nth=1)):
        value = (await hover(client, path, at)).contents.value
        assert "?d_person: meters" in value
        assert "learned value: 2.15 m, optimal 1.9 .. 2.4 m" in value
        assert "learned from: demos/p.toml" in value


async def test_hover_on_an_unlearned_hole_and_on_expressions(client, tmp_path):
    text = (
        "domain { objects car }\n"
        "preference p -> {a, b} {\n"
        "    a when distance_to(car) > ?d in 0..30 and slope < 10\n"
        "    b otherwise\n"
        "}\n"
    )
    path = tmp_path / "types.syn"
    await open_document(client, path, text)
    hole = (await hover(client, path, position_of(text, "?d"))).contents.value
    assert "?d: meters" in hole and "not learned yet" in hole and "range: 0 .. 30 m" in hole
    # On `>`: the comparison, a bool. On `10`: a number in the unit slope needs.
    comparison = await hover(client, path, position_of(text, "> ?d"))
    assert "```synapse\nbool\n```" in comparison.contents.value
    number = await hover(client, path, position_of(text, "10"))
    assert "degrees" in number.contents.value
    label = await hover(client, path, position_of(text, "b otherwise"))
    assert "b: {a, b}" in label.contents.value


async def test_hover_in_plain_text_for_clients_without_markdown(bare_client, parking):
    path = EXAMPLES / "parking.syn"
    await open_document(bare_client, path, parking)
    result = await hover(bare_client, path, position_of(parking, "is_on"))
    assert result.contents.kind == types.MarkupKind.PlainText
    assert result.contents.value.startswith("concept is_on(t: terrain) -> bool")


async def test_nothing_to_hover_on_whitespace(client, parking):
    path = EXAMPLES / "parking.syn"
    await open_document(client, path, parking)
    assert await hover(client, path, types.Position(line=6, character=0)) is None
