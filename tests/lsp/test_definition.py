"""Go to definition: into the prelude, to a hole's first use, to a domain entry."""

from __future__ import annotations

import pytest
from conftest import EXAMPLES, open_document, path_of, position_of
from lsprotocol import types

pytestmark = pytest.mark.asyncio


async def definition(client, path, position) -> types.Location | None:
    result = await client.text_document_definition_async(
        types.DefinitionParams(
            text_document=types.TextDocumentIdentifier(uri=path.as_uri()),
            position=position,
        )
    )
    assert result is None or isinstance(result, types.Location), result
    return result


def text_at(location: types.Location) -> str:
    lines = path_of(location.uri).read_text().splitlines()
    r = location.range
    assert r.start.line == r.end.line
    return lines[r.start.line][r.start.character : r.end.character]


async def test_a_prelude_concept_goes_to_the_materialised_prelude(client, parking):
    path = EXAMPLES / "parking.syn"
    await open_document(client, path, parking)
    location = await definition(client, path, position_of(parking, "is_on"))
    assert location.uri.endswith("/synapse-stdlib/prelude.syn")
    assert text_at(location) == "is_on"
    line = path_of(location.uri).read_text().splitlines()[location.range.start.line]
    assert line.startswith("concept is_on(t: terrain)")
    builtin = await definition(client, path, position_of(parking, "distance_to"))
    assert text_at(builtin) == "distance_to"


async def test_a_library_concept_goes_to_its_library(client, parking):
    # `has_mark` comes from the standard library module `parking`.
    path = EXAMPLES / "parking.syn"
    await open_document(client, path, parking)
    location = await definition(client, path, position_of(parking, "has_mark"))
    assert location.uri.endswith("/synapse-stdlib/parking.syn")
    assert text_at(location) == "has_mark"


async def test_holes_go_to_their_first_use_and_classes_to_the_domain(client, parking):
    path = EXAMPLES / "parking.syn"
    await open_document(client, path, parking)
    learned = position_of(parking, "?d_person   =", delta=1)
    hole = await definition(client, path, learned)
    assert hole.uri == path.as_uri()
    assert hole.range.start == position_of(parking, "?d_person")
    cls = await definition(client, path, position_of(parking, "(car,", delta=1))
    assert cls.range.start == position_of(parking, "car,")


async def test_local_definitions_in_an_unsaved_document(client, tmp_path):
    text = (
        "domain { objects car }\n"
        "concept near(o: object, d: meters) -> bool = distance_to(o) < d\n"
        "preference p -> {a, b} {\n    a when near(car, 2)\n    b otherwise\n}\n"
    )
    path = tmp_path / "local.syn"
    await open_document(client, path, text)
    concept = await definition(client, path, position_of(text, "near(car"))
    assert concept.uri == path.as_uri()
    assert concept.range.start == position_of(text, "near")
    param = await definition(client, path, position_of(text, "distance_to(o)", delta=12))
    assert param.range.start == position_of(text, "o: object")
    label = await definition(client, path, position_of(text, "b otherwise"))
    assert label.range.start == position_of(text, "b}")
    assert await definition(client, path, position_of(text, "2)")) is None


async def test_a_concept_of_an_imported_file_goes_to_that_file(client, tmp_path):
    lib = tmp_path / "lib.syn"
    lib.write_text("concept anywhere = true\n")
    text = 'import "lib.syn"\nconcept here = anywhere\n'
    path = tmp_path / "main.syn"
    assert await open_document(client, path, text) == []
    location = await definition(client, path, position_of(text, "anywhere\n"))
    assert path_of(location.uri).resolve() == lib.resolve()
    assert text_at(location) == "anywhere"
