"""The repository stands alone, and its documentation says what the code does.

- No tracked file points at documents outside the repository (the project's own docs are in docs/).
- Every relative link of README.md, CONTRIBUTING.md and docs/*.md points at a file that exists (and at
  a heading that exists, for links with an anchor into a markdown file).
- The JSON contract of docs/cli.md: every ``json-keys`` block names a command; the command is run
  in-process on a coarsened copy of the embedded case (``--case`` added), and every key the block
  lists must be in its ``--json`` output (or in the file the block names), and every file it lists
  must exist. The numbers are checked elsewhere; here only the contract.
"""

from __future__ import annotations

import csv
import functools
import json
import re
import shlex
import subprocess
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
CLI_DOC = ROOT / "docs" / "cli.md"
LINKED_DOCUMENTS = ("README.md", "CONTRIBUTING.md", *sorted(str(p.relative_to(ROOT)) for p in ROOT.glob("docs/*.md")))

# Spelled in pieces so that this file does not match itself.
OUTSIDE_REFERENCES = ("../" + "shared", "shared/" + "notes", "interfaces" + ".md", "notes " + "§")


# --- the repository stands alone --------------------------------------------------------------------


def _tracked_files() -> list[Path]:
    try:
        listing = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True, timeout=60
        ).stdout.decode()
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git work tree (the check runs on the repository)")
    return [ROOT / name for name in listing.split("\0") if name]


def test_no_tracked_file_points_outside_the_repository() -> None:
    offending = []
    for path in _tracked_files():
        if not path.is_file():  # deleted in the work tree, not yet committed
            continue
        text = path.read_bytes().decode("utf-8", errors="ignore").lower()
        for number, line in enumerate(text.splitlines(), start=1):
            offending += [f"{path.relative_to(ROOT)}:{number}: {r}" for r in OUTSIDE_REFERENCES if r in line]
    assert not offending, "\n".join(offending)


# One spelling (American, as the JSON keys shear_center_m and the time key factorize have it). Spelled in
# pieces so that this file does not match itself. The flow record's older keys stay for the output
# contract (docs/cli.md): they are the only allowed uses.
BRITISH_SPELLINGS = re.compile("cent" + "re|factor" + "is(e|ed|es|ing|ation)", re.IGNORECASE)
KEPT_KEYS = re.compile('"(time_s\\.)?factor' + 'isation"|"factor' + 'ised"|"resolve_factor' + 'ised"')


def test_one_spelling_of_center_and_factorize() -> None:
    """Code and documents say center and factorize; only the flow record's contract keys keep the older spelling."""
    offending = []
    for path in _tracked_files():
        if not path.is_file() or path.suffix not in (".py", ".md", ".toml"):
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
            if BRITISH_SPELLINGS.search(KEPT_KEYS.sub("", line)):
                offending.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    assert not offending, "\n".join(offending)


def test_the_contributor_guide_is_contributing_md() -> None:
    names = {path.name for path in _tracked_files()}
    assert "CONTRIBUTING.md" in names
    assert "DEVELOPERS.md" not in names and not (ROOT / "DEVELOPERS.md").exists()


# --- links ------------------------------------------------------------------------------------------

_FENCE = re.compile(r"^```.*?^```", re.MULTILINE | re.DOTALL)
_LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
_HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*$", re.MULTILINE)


def _anchors(markdown: str) -> set[str]:
    """GitHub's heading anchors: lower case, punctuation dropped, spaces to hyphens, -1, -2 for repeats."""
    seen: dict[str, int] = {}
    anchors = set()
    for heading in _HEADING.findall(_FENCE.sub("", markdown)):
        slug = re.sub(r"[^\w\- ]", "", heading.lower()).replace(" ", "-")
        count = seen.get(slug, 0)
        seen[slug] = count + 1
        anchors.add(slug if count == 0 else f"{slug}-{count}")
    return anchors


@pytest.mark.parametrize("document", LINKED_DOCUMENTS)
def test_relative_links_point_at_existing_files(document: str) -> None:
    source = ROOT / document
    text = source.read_text(encoding="utf-8")
    broken = []
    for target in _LINK.findall(_FENCE.sub("", text)):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto: ...
            continue
        file_part, _, anchor = target.partition("#")
        linked = (source.parent / file_part).resolve() if file_part else source
        if not linked.exists():
            broken.append(f"{target}: no such file")
        elif anchor and linked.suffix == ".md" and anchor not in _anchors(linked.read_text(encoding="utf-8")):
            broken.append(f"{target}: no heading with that anchor")
    assert not broken, f"{document}: " + "; ".join(broken)


# --- the JSON contract of docs/cli.md ---------------------------------------------------------------


def _contract_blocks() -> list[dict[str, Any]]:
    blocks = re.findall(r"^```json-keys\n(.*?)^```", CLI_DOC.read_text(encoding="utf-8"), re.MULTILINE | re.DOTALL)
    return [json.loads(block) for block in blocks]


BLOCKS = _contract_blocks()
RUNS = list(dict.fromkeys(block["run"] for block in BLOCKS))  # in the order of the page


def _command_name(run: str) -> str:
    """``foilfsi convergence bem --out OUT`` -> ``convergence bem``; ``compare --suite ...`` -> ``compare --suite``."""
    words = shlex.split(run)[1:]
    name = " ".join(words[:2]) if words[0] in ("case", "convergence") else words[0]
    return f"{name} --suite" if "--suite" in words else name


def test_the_contract_covers_every_command_with_json() -> None:
    expected = {"case show", "section", "structure", "flow", "fsi", "compare", "compare --suite"}
    expected |= {"convergence section", "convergence fem3d", "convergence bem", "sweep"}
    assert {_command_name(run) for run in RUNS} == expected
    assert {shlex.split(run)[3] for run in RUNS if _command_name(run) == "structure"} == {"1d", "3d"}
    for block in BLOCKS:
        assert set(block) <= {"run", "stdout", "file", "keys", "files"} and block["keys"]
        assert block.get("stdout") or block.get("file"), block["run"]


def has_key_path(value: Any, path: str) -> bool:
    """Whether ``value`` holds the dotted ``path`` (``a.b``: key b in object a; ``a[].b``: in every element)."""
    if not path:
        return True
    head, dot, rest = path.partition(".")
    if head.endswith("[]"):
        items = value.get(head[:-2]) if isinstance(value, dict) else None
        return isinstance(items, list) and bool(items) and all(has_key_path(item, rest) for item in items)
    return isinstance(value, dict) and head in value and (not dot or has_key_path(value[head], rest))


def test_key_paths_follow_objects_and_lists() -> None:
    record = {"a": {"b": 1}, "rows": [{"x": 1}, {"x": 2, "y": 3}], "empty": []}
    assert has_key_path(record, "a.b") and has_key_path(record, "rows[].x") and has_key_path(record, "a")
    assert not has_key_path(record, "a.c") and not has_key_path(record, "rows[].y")
    assert not has_key_path(record, "empty[].x") and not has_key_path(record, "a.b.c")


@pytest.fixture(scope="module")
def docs_case_file(tmp_path_factory: pytest.TempPathFactory) -> str:
    """The reduced case of conftest (coarse panels, section and beam) with three small 3D levels."""
    from conftest import coarse_case_file

    def level(chordwise_nodes: int, span_layers: int, thickness_elements: int) -> dict[str, int]:
        return {
            "chordwise_nodes": chordwise_nodes,
            "span_layers": span_layers,
            "thickness_elements": thickness_elements,
        }

    small_levels = {
        "mesh.fem3d.coarse": level(9, 8, 1),
        "mesh.fem3d.medium": level(11, 10, 1),
        "mesh.fem3d.fine": level(13, 12, 2),
    }
    return str(coarse_case_file(tmp_path_factory.mktemp("docs-case"), small_levels))


def _missing_keys(record: Any, keys: list[str]) -> list[str]:
    return [key for key in keys if not has_key_path(record, key)]


def _missing_columns(path: Path, columns: list[str]) -> list[str]:
    with path.open(newline="", encoding="utf-8") as handle:
        header = next(csv.reader(handle))
    return [column for column in columns if column not in header]


@pytest.mark.filterwarnings("ignore::UserWarning")  # the coarse free surface resolves the waves poorly
@pytest.mark.parametrize("run", RUNS)
def test_documented_keys_are_in_the_real_output(
    run: str, docs_case_file: str, tmp_path: Path, capsys: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    from foilfsi.cli import main

    out = tmp_path / "out"

    def concrete(token: str) -> str:
        return str(out) + token[3:] if token == "OUT" or token.startswith("OUT/") else token

    program, *argv = shlex.split(run)
    assert program == "foilfsi"
    argv = [concrete(token) for token in argv]
    if argv[0] == "sweep":
        pytest.importorskip("distributed")
    if "--suite" in argv:  # the suite runs its own embedded cases: here the coarsened one only
        from foilfsi.studies import suite

        monkeypatch.setattr(suite, "run_suite", functools.partial(suite.run_suite, cases=[docs_case_file]))
        monkeypatch.setattr(suite, "stage_count", functools.partial(suite.stage_count, cases=[docs_case_file]))
    else:
        argv += ["--case", docs_case_file]
    code = main(argv)
    captured = capsys.readouterr()
    assert code == 0, captured.err
    stdout = json.loads(captured.out)
    for block in (b for b in BLOCKS if b["run"] == run):
        if block.get("stdout"):
            missing = _missing_keys(stdout, block["keys"])
        elif block["file"].endswith(".csv"):
            missing = _missing_columns(Path(concrete(block["file"])), block["keys"])
        else:
            missing = _missing_keys(
                json.loads(Path(concrete(block["file"])).read_text(encoding="utf-8")), block["keys"]
            )
        assert not missing, f"{block.get('file', 'stdout')} of '{run}' lacks {missing}"
        absent = [name for name in block.get("files", []) if not Path(concrete(name)).is_file()]
        assert not absent, f"'{run}' did not write {absent}"
