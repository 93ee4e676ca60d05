"""The docs stay true: every example in README.md and docs/*.md runs, every output shown is
real, every relative link resolves; and the generated robot validator matches its schema.

Per page (README.md and each docs/*.md), the way the README has always been checked:
- every line of a ```sh block that starts with `jaccli ` exits 0 (text after "  #" is a
  comment; in a pipeline `jaccli … | jaccli …` each jaccli stage gets the previous one's
  output on stdin, and the first stage that is not jaccli, such as `jq`, ends the run);
- every ```console block is `$ jaccli …` then its output, line for line, where a line
  "…" stands for lines left out;
- every ```python block runs.
Test ids name the page and the line of the block, e.g. `docs/fk.md:12`.
"""

import json
import pathlib
import re
import shlex
import shutil

import pytest

from jaccli._robot_schema import SCHEMA

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
PAGES = ["README.md"] + sorted(f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md"))
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def _blocks(lang: str):
    """(page, line of the block's first content line, text) for each ```lang block."""
    for page in PAGES:
        text = (ROOT / page).read_text()
        for m in FENCE.finditer(text):
            if m.group(1) == lang:
                yield page, text.count("\n", 0, m.start(2)) + 1, m.group(2)


def _params(items):
    return [pytest.param(*item, id=f"{item[0]}:{item[1]}") for item in items]


def test_generated_validator_matches_schema_file():
    """Run `python tests/tools/gen_validator.py` after editing schemas/robot.schema.json."""
    assert SCHEMA == json.loads((ROOT / "schemas" / "robot.schema.json").read_text())


def test_readme_opens_with_the_two_commands():
    block = README.split("```sh\n", 1)[1].split("```", 1)[0].strip().splitlines()
    assert block[0] == "pip install . && jaccli jacobian planar-2r -q 30,45 --deg"
    assert block[1] == "pip install '.[test]' && python -m pytest"
    ci = (ROOT / ".ci" / "run").read_text()
    assert "pip install --quiet '.[test]'" in ci and ci.strip().endswith("python -m pytest")


def _commands():
    for page, first, block in _blocks("sh"):
        lines = block.splitlines()
        k = 0
        while k < len(lines):
            start, line = k, lines[k]
            while line.endswith("\\") and k + 1 < len(lines):
                k += 1
                line = line[:-1] + " " + lines[k].strip()
            k += 1
            line = line.split("  #")[0].strip()
            if line.startswith("jaccli "):
                yield page, first + start, line


#: What the docs' examples read, by paths relative to the repository root.
DOC_INPUTS = ("examples", "tests/data", "schemas", "benchmarks")


@pytest.fixture(scope="session")
def doc_tree(tmp_path_factory):
    """A copy of :data:`DOC_INPUTS` in a temporary folder, without the pictures: the
    examples write their pictures and files there, never into the repository (the
    pictures are made again only by examples/pictures/make.sh)."""
    tree = tmp_path_factory.mktemp("docs-tree")
    for folder in DOC_INPUTS:
        shutil.copytree(ROOT / folder, tree / folder, ignore=shutil.ignore_patterns("*.png", "__pycache__"))
    return tree


@pytest.fixture
def at_root(monkeypatch, doc_tree):
    """The docs' paths (tests/data/…, examples/…) are relative to the repository root;
    the examples run in :func:`doc_tree`, where the same paths resolve."""
    monkeypatch.chdir(doc_tree)


@pytest.mark.parametrize("page, line, cmd", _params(_commands()))
def test_doc_commands_run(run, at_root, page, line, cmd):
    stdin = None
    for stage in cmd.split(" | "):
        argv = shlex.split(stage)
        if argv[0] != "jaccli":
            break
        res = run(*argv[1:], input=stdin)
        assert res.exit_code == 0, f"{page}:{line}: {stage}\n{res.stderr}"
        stdin = res.stdout


def _console_commands():
    for page, line, block in _blocks("console"):
        yield page, line, block.split("\n", 1)[0].removeprefix("$ ")


def test_every_picture_is_made_by_make_sh_as_the_docs_show():
    """examples/pictures/make.sh runs the commands the docs show for the pictures there,
    and makes every one of them; the doc examples themselves write into a copy."""
    script = [line for line in (ROOT / "examples/pictures/make.sh").read_text().splitlines()
              if line.startswith("jaccli ")]
    shown = [cmd for _, _, cmd in [*_commands(), *_console_commands()] if " examples/pictures/" in cmd]
    assert sorted(script) == sorted(shown)
    made = {re.search(r"(?:-o|--plot) examples/pictures/(\S+)", line).group(1) for line in script}
    assert made == {p.name for p in (ROOT / "examples/pictures").glob("*.png")}


def test_every_page_has_checked_examples():
    """A page without a command, output or program that the tests run can drift unseen."""
    checked = {page for kind in ("sh", "console", "python") for page, _, _ in _blocks(kind)}
    about_the_project = {"docs/README.md", "docs/development.md", "docs/dependencies.md"}
    assert set(PAGES) - about_the_project - checked == set()


@pytest.mark.parametrize("page, line, block", _params(_blocks("console")))
def test_doc_console_blocks_are_real_output(run, at_root, page, line, block):
    first, *shown = block.rstrip("\n").splitlines()
    assert first.startswith("$ jaccli "), f"{page}:{line}: a console block starts with '$ jaccli '"
    res = run(*shlex.split(first[2:])[1:])
    assert res.exit_code == 0, res.stderr
    _assert_shown(res.stdout.rstrip("\n").splitlines(), shown, f"{page}:{line}")


def _assert_shown(actual: list[str], shown: list[str], where: str) -> None:
    """Lines shown in the docs appear in order; a line "…" stands for lines left out."""
    if "…" not in shown:
        assert actual == shown, where
        return
    pos = 0
    for segment in "\n".join(shown).split("…"):
        lines = segment.strip("\n").splitlines()
        if not lines:
            continue
        while actual[pos:pos + len(lines)] != lines:
            pos += 1
            assert pos <= len(actual), f"{where}: lines not in the output: {lines}"
        pos += len(lines)


@pytest.mark.parametrize("page, line, block", _params(_blocks("python")))
def test_doc_python_blocks_run(at_root, page, line, block):
    scope: dict = {}
    exec(compile("\n" * (line - 1) + block, page, "exec"), scope)  # noqa: S102 - the project's own docs


# ---------------------------------------------------------------- links

def _slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _anchors(page: str) -> set[str]:
    seen: dict[str, int] = {}
    out = set()
    for m in re.finditer(r"^#{1,6} (.*)$", FENCE.sub("", (ROOT / page).read_text()), re.M):
        slug = _slug(m.group(1))
        out.add(slug if slug not in seen else f"{slug}-{seen[slug]}")
        seen[slug] = seen.get(slug, 0) + 1
    return out


def _links(page: str):
    prose = re.sub(r"`[^`\n]*`", "", FENCE.sub("", (ROOT / page).read_text()))
    return re.findall(r"\]\(([^)\s]+)\)", prose)


@pytest.mark.parametrize("page", PAGES)
def test_relative_links_resolve(page):
    bad = []
    for target in _links(page):
        if re.match(r"[a-z]+:", target):
            continue
        path, _, anchor = target.partition("#")
        file = (ROOT / page).parent / path if path else ROOT / page
        if not file.exists():
            bad.append(f"{target}: no such file")
        elif anchor and file.suffix == ".md" and anchor not in _anchors(str(file.relative_to(ROOT))):
            bad.append(f"{target}: no heading with that anchor")
    assert not bad, f"{page}: " + "; ".join(bad)


def test_docs_index_lists_every_page():
    """docs/README.md links every page in docs/ (add a new page there)."""
    linked = {t.partition("#")[0] for t in _links("docs/README.md")}
    missing = [p for p in PAGES if p.startswith("docs/") and p != "docs/README.md" and p[5:] not in linked]
    assert not missing, f"add to docs/README.md: {missing}"
