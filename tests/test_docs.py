"""The documentation against the code: every run-spec key and its default in docs/runs.md,
every config key of the schemas in config/README.md, the links between the pages, the
README's length, and no words about how the project was made in its tracked text files."""
import pathlib
import re
import subprocess

import pytest
import yaml

from silodem.spec import DEFAULTS, read_yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCHEMAS = ROOT / "workflow/schemas"


def table_rows(text: str, heading: str) -> list[list[str]]:
    """The cells of the Markdown table rows in the section that starts with ``heading`` (up
    to the next heading of the same or a higher level), header and separator rows left out."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("#") and heading in line)
    level = len(lines[start]) - len(lines[start].lstrip("#"))
    rows = []
    for line in lines[start + 1:]:
        if line.startswith("#") and len(line) - len(line.lstrip("#")) <= level:
            break
        if line.startswith("|") and not set(line) <= set("|- "):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows[1:]                                     # without the header row


def code_cell(cell: str) -> str:
    assert cell.startswith("`") and cell.endswith("`"), f"not a code cell: {cell!r}"
    return cell[1:-1]


def flat(mapping: dict, prefix: str = "") -> dict:
    """{dotted key: value} of a nested mapping (lists are values)."""
    out = {}
    for key, value in mapping.items():
        if isinstance(value, dict):
            out.update(flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def test_runs_page_lists_every_spec_key_with_the_code_s_default():
    """docs/runs.md's key table: one row per key of silodem.spec.DEFAULTS (nested keys dotted),
    in any order, each with the code's default written as YAML, and no other key."""
    rows = table_rows((ROOT / "docs/runs.md").read_text(), "## Every spec key")
    documented = {code_cell(r[0]): read_yaml(code_cell(r[1]), f"default of {r[0]}") for r in rows}
    assert len(documented) == len(rows), "a key is listed twice"
    defaults = flat(DEFAULTS)
    assert sorted(set(defaults) - set(documented)) == [], "spec keys missing from docs/runs.md"
    assert sorted(set(documented) - set(defaults)) == [], "docs/runs.md lists keys the spec does not have"
    wrong = {k: (documented[k], v) for k, v in defaults.items()
             if documented[k] != v or isinstance(documented[k], bool) != isinstance(v, bool)}
    assert wrong == {}, "docs/runs.md states other defaults than silodem.spec.DEFAULTS (doc, code)"


def _load_schema(name: str) -> dict:
    return yaml.safe_load((SCHEMAS / name).read_text())


def _resolve(node, current: str):
    """(the schema node with its $ref followed, the file it now lies in)."""
    while isinstance(node, dict) and "$ref" in node:
        file, _, pointer = node["$ref"].partition("#")
        file = file or current
        target = _load_schema(file)
        for part in pointer.strip("/").split("/"):
            target = target[part]
        node, current = {**target, **{k: v for k, v in node.items() if k != "$ref"}}, file
    return node, current


def schema_keys(node, current: str, prefix: str = "") -> list[str]:
    """Every property of a JSON schema as a dotted key; a mapping of free names
    (additionalProperties with a schema) as ``<name>``."""
    node, current = _resolve(node, current)
    if not isinstance(node, dict):
        return []
    out = []
    for name, sub in (node.get("properties") or {}).items():
        out += [prefix + name] + schema_keys(sub, current, f"{prefix}{name}.")
    if isinstance(node.get("additionalProperties"), dict):
        out += [prefix + "<name>"] + schema_keys(node["additionalProperties"], current, f"{prefix}<name>.")
    return out


def _pattern(documented: str) -> re.Pattern:
    """A documented key as a pattern: each ``<...>`` part stands for any one name."""
    return re.compile(r"\.".join("[^.]+" if re.fullmatch(r"<[^.>]+>", p) else re.escape(p)
                                 for p in documented.split(".")))


@pytest.mark.parametrize("schema", ["config.schema.yaml", "paper_points.schema.yaml", "sensitivity.schema.yaml"])
def test_config_readme_lists_every_schema_key_and_no_other(schema):
    """config/README.md has a section per schema whose table lists every property of the
    schema (with the shared blocks of common.schema.yaml it refers to), and nothing else."""
    rows = table_rows((ROOT / "config/README.md").read_text(), f"(`workflow/schemas/{schema}`)")
    documented = [code_cell(r[0]) for r in rows]
    assert all(len(r) == 4 and r[1] and r[2] and r[3] for r in rows), "a row without default, units or meaning"
    keys = schema_keys(_load_schema(schema), schema)
    patterns = {d: _pattern(d) for d in documented}
    missing = [k for k in keys if not any(p.fullmatch(k) for p in patterns.values())]
    assert missing == [], f"schema keys missing from config/README.md's {schema} table"
    extra = [d for d, p in patterns.items() if not any(p.fullmatch(k) for k in keys)]
    assert extra == [], f"config/README.md's {schema} table lists keys the schema does not have"


def test_every_shared_schema_block_is_used():
    """Each block of common.schema.yaml is referred to by one of the schemas documented."""
    text = "".join((SCHEMAS / s).read_text() for s in ("config.schema.yaml", "paper_points.schema.yaml",
                                                        "sensitivity.schema.yaml"))
    for name in _load_schema("common.schema.yaml")["definitions"]:
        assert f"common.schema.yaml#/definitions/{name}" in text or name == "positive", name


def _slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower().replace("`", ""))
    return text.replace(" ", "-")


def _pages() -> list[pathlib.Path]:
    return [ROOT / "README.md", ROOT / "CHANGELOG.md", ROOT / "config/README.md", ROOT / "tests/README.md",
            *sorted((ROOT / "docs").glob("*.md")), *sorted((ROOT / "reference").glob("*/README.md"))]


def test_links_between_the_pages_resolve():
    """Every relative link of the README, the docs pages and the other READMEs names a file
    that exists, and an anchor a heading of that file."""
    bad = []
    for page in _pages():
        text = re.sub(r"```.*?```", "", page.read_text(), flags=re.S)
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+:", target):
                continue
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            if not dest.exists():
                bad.append(f"{page.relative_to(ROOT)}: {target} (no such file)")
            elif anchor and dest.suffix == ".md":
                headings = [_slug(h) for h in re.findall(r"^#+ (.*)$", dest.read_text(), flags=re.M)]
                if anchor not in headings:
                    bad.append(f"{page.relative_to(ROOT)}: {target} (no such heading)")
    assert bad == []


def test_readme_is_short_and_links_every_docs_page():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 250
    for page in sorted((ROOT / "docs").glob("*.md")):
        assert f"docs/{page.name}" in readme, f"README.md does not link docs/{page.name}"


#: words about how the project was made, not about what it is (case-insensitive)
HISTORY = re.compile("|".join([
    r"\bsessions?\b",
    r"\bissues? #?\d+",
    r"\bthe issue'?s\b",
    r"\bhelper\b",
    r"\bhelpers? \d+",
    r"\b(this|the) (afternoon|morning|evening|night)('s)?\b",
    r"(?<![.\w])(today|yesterday|tonight)\b",
    r"\b\d{1,2}:\d{2}(:\d{2})? ?UTC\b",
    r"\brounds? of work\b",
    r"\bWIP\b",
]), re.I)
#: the same words in their technical senses: pytest's session scope, a POSIX process session
TECHNICAL = re.compile(r"scope=\"session\"|session[- ]scoped|session fixtures?|once per session|"
                       r"daemon's session|process session", re.I)
#: data and binary files, and the files whose subject is the history
NOT_TEXT = {".nc", ".png", ".pdf", ".csv", ".tsv", ".npz", ".fill", ".gz", ".zip"}
HISTORY_FILES = {"CHANGELOG.md", "tests/test_docs.py"}


def _tracked_text_files() -> list[str]:
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    files = []
    for name in filter(None, out.decode().split("\0")):
        path = ROOT / name
        if name in HISTORY_FILES or path.suffix in NOT_TEXT or not path.is_file():
            continue
        data = path.read_bytes()
        if b"\0" not in data:
            files.append(name)
    return files


def test_no_words_about_how_the_project_was_made():
    """Tracked text files (README, docs, configs, code, comments, docstrings, test names)
    describe the code and the results as they are; the history is in the git log and
    CHANGELOG.md.  Fails naming each file, line and word."""
    found = []
    for name in _tracked_text_files():
        for number, line in enumerate((ROOT / name).read_text(errors="replace").splitlines(), 1):
            for match in HISTORY.finditer(TECHNICAL.sub("", line)):
                found.append(f"{name}:{number}: {match.group(0)!r}")
    assert found == []


def test_code_and_configs_refer_to_pages_that_exist():
    """A page that a code comment, a docstring or a config names (docs/NAME.md, a folder's
    README.md) is in the repository; no reference to design notes that are not."""
    bad = []
    for name in _tracked_text_files():
        if name.endswith(".md"):                        # Markdown links: the test above
            continue
        text = (ROOT / name).read_text(errors="replace")
        if re.search(r"design notes|DESIGN\.md", text, re.I):
            bad.append(f"{name}: design notes")
        for page in re.findall(r"\b((?:[\w.-]+/)*(?:docs/[\w-]+\.md|[\w.-]+/README\.md))", text):
            if not (ROOT / page).is_file():
                bad.append(f"{name}: {page}")
    assert bad == []
