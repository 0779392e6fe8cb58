"""Provenance: the git revision recorded is that of the checkout tracking the package."""
import subprocess

from silodem.provenance import git_revision


def git(cwd, *args):
    return subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@example.org", *args], cwd=cwd,
                          capture_output=True, text=True, check=True).stdout.strip()


def test_git_revision_ignores_an_enclosing_checkout(tmp_path):
    """A package sitting untracked inside another repository records 'unknown', not that
    repository's revision; once tracked there, its revision (and '-dirty' when modified)."""
    git(tmp_path, "init", "-q")
    (tmp_path / "other.txt").write_text("x")
    git(tmp_path, "add", "other.txt")
    git(tmp_path, "commit", "-q", "-m", "other")
    module = tmp_path / "pkg" / "mod.py"
    module.parent.mkdir()
    module.write_text("")
    assert git_revision(module) == "unknown"
    git(tmp_path, "add", "pkg/mod.py")
    git(tmp_path, "commit", "-q", "-m", "pkg")
    assert git_revision(module) == git(tmp_path, "rev-parse", "HEAD")
    module.write_text("changed")
    assert git_revision(module).endswith("-dirty")


def test_provenance_names_the_revision_read_at_import(monkeypatch):
    """A file written hours into a run names the code the process imported, not the checkout
    of that moment: provenance() reports REVISION_AT_IMPORT, never a fresh git call."""
    from silodem import provenance as prov
    monkeypatch.setattr(prov, "REVISION_AT_IMPORT", "0123abc-at-import")
    monkeypatch.setattr(prov, "git_revision", lambda *a: "fresh-call")
    assert prov.provenance()["git_revision"] == "0123abc-at-import"
