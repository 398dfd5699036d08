"""Diagnostics: the same codes, messages and places as `synapse check`."""

from __future__ import annotations

import json
import subprocess

import pytest
from conftest import SYNAPSE, change_document, codes, open_document, path_of
from lsprotocol import types

pytestmark = pytest.mark.asyncio

# Each line has one problem; the last line puts two astral characters (two UTF-16
# units each) before the problem, so its column differs from a character count.
BROKEN = """\
domain {
    objects  car, person
    terrains sidewalk, road
}

concept is_on(t: terrain) -> bool = terrain == t

preference p -> {safe, unsafe} {
    safe   when is_on(sidewalk) and is_far_away_from(persn, ?d)
    safe   when distance_to(car) > 2 deg
    unsafe otherwise
}
learned from "\U0001F697\U0001F697 demos" { ?nope = 1 m }
"""


async def test_errors_arrive_with_codes_ranges_and_severities(client, tmp_path):
    path = tmp_path / "broken.syn"
    diagnostics = await open_document(client, path, BROKEN)
    assert codes(diagnostics) == ["E0203", "E0202", "E0302", "W0405"]
    by_code = {d.code: d for d in diagnostics}

    unknown = by_code["E0202"]
    assert unknown.range == types.Range(
        start=types.Position(line=8, character=53),
        end=types.Position(line=8, character=58),
    )
    assert unknown.severity == types.DiagnosticSeverity.Error
    assert unknown.source == "synapse"
    assert unknown.message.startswith(
        "`persn` is not an object class of the domain [unknown-class]"
    )
    assert "help: did you mean `person`?" in unknown.message

    stale = by_code["W0405"]
    assert stale.severity == types.DiagnosticSeverity.Warning
    # 26 characters precede `?nope`, two of them astral: 28 UTF-16 code units.
    assert stale.range.start == types.Position(line=12, character=28)


async def test_secondary_labels_become_related_information(client, tmp_path):
    path = tmp_path / "broken.syn"
    diagnostics = await open_document(client, path, BROKEN)
    duplicate = next(d for d in diagnostics if d.code == "E0203")
    assert duplicate.range.start.line == 5
    (related,) = duplicate.related_information
    assert related.message == "first defined here"
    # The first definition is in the prelude, materialised as a file to jump to.
    assert related.location.uri.endswith("/synapse-stdlib/prelude.syn")
    prelude = path_of(related.location.uri).read_text().splitlines()
    assert prelude[related.location.range.start.line].startswith("concept is_on")

    mismatch = next(d for d in diagnostics if d.code == "E0302")
    assert [r.message for r in mismatch.related_information] == ["this is `meters`"]


async def test_the_same_diagnostics_as_synapse_check(client, tmp_path):
    """Saved to disk, the text gives `synapse check --format json` the same report."""
    path = tmp_path / "broken.syn"
    path.write_text(BROKEN)
    report = subprocess.run(
        [SYNAPSE, "check", "--format", "json", str(path)],
        capture_output=True,
        text=True,
        check=False,
    )
    expected = [d for d in json.loads(report.stdout) if d["file"] == str(path)]
    diagnostics = await open_document(client, path, BROKEN)
    assert [d.code for d in diagnostics] == [d["code"] for d in expected]
    for lsp, cli in zip(diagnostics, expected):
        assert lsp.message.startswith(f"{cli['message']} [{cli['name']}]")
        assert lsp.range.start.line == cli["line"] - 1
        severity = {"error": 1, "warning": 2}[cli["severity"]]
        assert lsp.severity == severity


async def test_unsaved_text_is_checked_and_changes_recheck(client, tmp_path):
    path = tmp_path / "p.syn"
    # The file on disk is fine; the editor's text is not.
    path.write_text("concept ok = true\n")
    diagnostics = await open_document(client, path, "concept bad = distance_to(car)\n")
    assert codes(diagnostics) == ["E0201"]
    fixed = await change_document(client, path, 2, "concept good = distance_to(tree) > 1\n"
                                  "domain { objects tree }\n")
    assert fixed == []


async def test_imports_resolve_beside_the_document(client, tmp_path):
    (tmp_path / "lib.syn").write_text(
        "/// Near the kerb.\nconcept near_kerb(d: meters) -> bool = distance_to(sidewalk) < d\n"
        "domain { terrains sidewalk }\n"
    )
    text = (
        'import "lib.syn"\n'
        "preference p -> {a, b} {\n    a when near_kerb(?k)\n    b otherwise\n}\n"
    )
    diagnostics = await open_document(client, tmp_path / "main.syn", text)
    assert diagnostics == []
    missing = await open_document(
        client, tmp_path / "other.syn", 'import "nowhere.syn"\n'
    )
    assert codes(missing) == ["E0206"]
    assert "note: cannot read" in missing[0].message


async def test_problems_of_imported_files_stay_with_them(client, tmp_path):
    (tmp_path / "lib.syn").write_text("concept broken = distance_to(nothing)\n")
    text = 'import "lib.syn"\nconcept fine = true\n'
    diagnostics = await open_document(client, tmp_path / "main.syn", text)
    assert diagnostics == []


async def test_closing_a_document_clears_its_diagnostics(client, tmp_path):
    path = tmp_path / "c.syn"
    assert codes(await open_document(client, path, "concept c = nope\n")) == ["E0201"]
    since = client.diagnostics_log.mark()
    client.text_document_did_close(
        types.DidCloseTextDocumentParams(
            text_document=types.TextDocumentIdentifier(uri=path.as_uri())
        )
    )
    params = await client.diagnostics_log.wait(since, path.as_uri())
    assert params.diagnostics == [] and params.version is None


async def test_an_unsaved_import_is_seen_by_the_documents_importing_it(client, tmp_path):
    lib = tmp_path / "lib.syn"
    lib.write_text("concept saved = true\n")
    main = tmp_path / "main.syn"
    text = 'import "lib.syn"\nconcept here = unsaved\n'
    assert codes(await open_document(client, main, text)) == ["E0201"]
    # Typing the concept into the open (unsaved) library fixes the importing document.
    since = client.diagnostics_log.mark()
    await open_document(client, lib, "concept unsaved = true\n")
    fixed = await client.diagnostics_log.wait(since, main.as_uri())
    assert fixed.diagnostics == []
    # Closing the library without saving: the file on disk counts again.
    since = client.diagnostics_log.mark()
    closing = types.TextDocumentIdentifier(uri=lib.as_uri())
    client.text_document_did_close(types.DidCloseTextDocumentParams(text_document=closing))
    again = await client.diagnostics_log.wait(since, main.as_uri())
    assert codes(list(again.diagnostics)) == ["E0201"]
