"""Document symbols: the outline, nested for clients that can show it, else flat."""

from __future__ import annotations

import pytest
from conftest import EXAMPLES, PRELUDE_SOURCE, open_document
from lsprotocol import types

pytestmark = pytest.mark.asyncio


async def symbols(client, path):
    return await client.text_document_document_symbol_async(
        types.DocumentSymbolParams(
            text_document=types.TextDocumentIdentifier(uri=path.as_uri())
        )
    )


async def test_nested_outline_of_an_example(client, parking):
    path = EXAMPLES / "parking.syn"
    await open_document(client, path, parking)
    outline = await symbols(client, path)
    assert [(s.name, s.kind) for s in outline] == [
        ("domain", types.SymbolKind.Namespace),
        ("is_parking", types.SymbolKind.Class),
        ("learned", types.SymbolKind.Namespace),
    ]
    domain, preference, learned = outline
    assert "person" in [c.name for c in domain.children]
    assert preference.detail == "{good, bad}"
    rules = [c.name for c in preference.children]
    assert len(rules) == 3 and rules[-1] == "bad otherwise"
    assert rules[0].startswith("good when is_on(road) and")
    assert [(c.name, c.detail) for c in learned.children][0] == ("?d_car", "0.6 m")


async def test_concepts_and_builtins_of_the_prelude(client):
    await open_document(client, PRELUDE_SOURCE, PRELUDE_SOURCE.read_text())
    outline = await symbols(client, PRELUDE_SOURCE)
    names = {s.name: s for s in outline}
    assert names["distance_to"].kind == types.SymbolKind.Field
    assert names["is_on"].detail == "(t: terrain) -> bool"


async def test_flat_symbols_for_clients_without_nesting(bare_client, parking):
    path = EXAMPLES / "parking.syn"
    await open_document(bare_client, path, parking)
    flat = await symbols(bare_client, path)
    assert all(isinstance(s, types.SymbolInformation) for s in flat)
    containers = {s.name: s.container_name for s in flat}
    assert containers["is_parking"] is None
    assert containers["bad otherwise"] == "is_parking"
