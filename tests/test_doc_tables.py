"""The docs' results tables of ``benchmarks/doc_tables.py`` are what its specs make of the result CSVs now."""

import pytest

from benchmarks.doc_tables import DOCS, SPECS, Spec, main


def block(spec: Spec) -> str:
    """:return: the text of the spec's page between its markers (exclusive), as ``write_between_markers`` writes it"""
    text = (DOCS / spec.page).read_text()
    begin, end = spec.markers()
    assert begin in text and end in text, f"{spec.page} lost its markers {begin} ... {end}"
    return text[text.index(begin) + len(begin) + 1 : text.index(end) - 1]


@pytest.mark.parametrize("spec", SPECS, ids=lambda spec: f"{spec.page}:{spec.marker}")
def test_block_is_the_csv(spec):
    assert block(spec) == spec.block(), f"docs/{spec.page} {spec.marker} is stale: run python -m benchmarks doc_tables"


def test_every_marker_appears_once_in_its_page():
    assert len({spec.marker for spec in SPECS}) == len(SPECS)
    for spec in SPECS:
        text = (DOCS / spec.page).read_text()
        for marker in spec.markers():
            assert text.count(marker) == 1, f"docs/{spec.page} has {marker} {text.count(marker)} times"


def test_check_names_a_stale_block(monkeypatch, capsys):
    spec = SPECS[0]
    monkeypatch.setattr(Spec, "block", lambda self: "stale" if self is spec else block(self))
    with pytest.raises(SystemExit) as exit_info:
        main(["--check"])
    assert exit_info.value.code == 1
    assert capsys.readouterr().err.splitlines()[1:] == [f"  docs/{spec.page} {spec.marker} (from {spec.csv})"]
