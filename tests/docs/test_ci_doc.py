"""docs/ci.md, the gate of a rig's repository: its GitHub Actions workflow has the structure it
describes, its pre-commit configuration pins a commit that has the hook, and the hook's entry
with its args, run in a git repository laid out as ci.md says, passes a good gain file and fails
a corrupted one."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from tests.conftest import REPO

CI_DOC = REPO / "docs" / "ci.md"
HOOKS = yaml.safe_load((REPO / ".pre-commit-hooks.yaml").read_text())


def _yaml_blocks() -> tuple[dict, dict]:
    """(the workflow, the pre-commit configuration): ci.md's two yaml blocks."""
    docs = [yaml.safe_load(b) for b in re.findall(r"```yaml\n(.*?)```", CI_DOC.read_text(), re.S)]
    assert len(docs) == 2, f"docs/ci.md must hold two yaml blocks, found {len(docs)}"
    workflow = next(d for d in docs if "jobs" in d)
    config = next(d for d in docs if "repos" in d)
    return workflow, config


def _steps() -> list[dict]:
    workflow, _ = _yaml_blocks()
    (job,) = workflow["jobs"].values()
    assert job["runs-on"].startswith("ubuntu")
    return job["steps"]


def _run_step(fragment: str) -> dict:
    steps = [s for s in _steps() if fragment in s.get("run", "")]
    assert len(steps) == 1, f"one workflow step must run {fragment!r}: {steps}"
    return steps[0]


def test_the_workflow_runs_on_push_and_pull_request():
    workflow, _ = _yaml_blocks()
    # PyYAML reads the key `on` as the boolean True (YAML 1.1)
    triggers = workflow.get("on", workflow.get(True))
    assert {"push", "pull_request"} <= set(triggers), triggers


def test_the_workflow_installs_checks_and_keeps_the_report():
    steps = _steps()
    uses = [s.get("uses", "") for s in steps]
    assert uses[0].startswith("actions/checkout@")
    python = next(s for s in steps if s.get("uses", "").startswith("actions/setup-python@"))
    assert str(python["with"]["python-version"]) == "3.11"
    install = _run_step("pip install")
    sha = re.search(r"umbilical-design@([0-9a-f]+)\"", install["run"])
    assert sha and len(sha.group(1)) == 40, install["run"]
    gate = _run_step("umbilical-design check-gains")["run"].split()
    assert gate[gate.index("--plant") + 1] == "plant.toml" and "gains*.toml" in gate
    report = _run_step("umbilical-design report")
    out = report["run"].split()[report["run"].split().index("--out") + 1]
    assert report.get("if") == "always()"
    upload = next(s for s in steps if s.get("uses", "").startswith("actions/upload-artifact@"))
    assert upload.get("if") == "always()"
    assert out.startswith(upload["with"]["path"].rstrip("/") + "/"), (out, upload)
    assert steps.index(upload) > steps.index(report) > steps.index(_run_step("umbilical-design check-gains"))


def _config_hook() -> tuple[dict, dict]:
    _, config = _yaml_blocks()
    (repo,) = config["repos"]
    (hook,) = repo["hooks"]
    return repo, hook


def test_the_pre_commit_config_pins_a_commit_with_the_hook():
    repo, hook = _config_hook()
    assert re.fullmatch(r"[0-9a-f]{40}", repo["rev"]), f"rev must be a commit SHA: {repo['rev']}"
    assert hook["id"] in {h["id"] for h in HOOKS}, (hook["id"], HOOKS)
    install_sha = re.search(r"@([0-9a-f]{40})\"", _run_step("pip install")["run"]).group(1)
    assert install_sha == repo["rev"], "the workflow and pre-commit must pin the same commit"
    if not (REPO / ".git").exists() or shutil.which("git") is None:
        pytest.skip("not a git checkout: the pinned commit cannot be looked up")
    shown = subprocess.run(["git", "-C", str(REPO), "show", f"{repo['rev']}:.pre-commit-hooks.yaml"],
                           capture_output=True, text=True)
    shallow = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--is-shallow-repository"], capture_output=True,
                             text=True).stdout.strip() == "true"
    if shown.returncode != 0 and shallow:
        pytest.skip("a shallow clone: the pinned commit is not in it")
    assert shown.returncode == 0, f"the pinned commit {repo['rev']} has no .pre-commit-hooks.yaml: {shown.stderr}"
    assert hook["id"] in {h["id"] for h in yaml.safe_load(shown.stdout)}


def _git(cwd: Path, *args: str) -> None:
    subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=cwd, check=True,
                   capture_output=True)


@pytest.fixture()
def rig_repo(tmp_path):
    """A rig repository as ci.md lays it out: plant.toml and gains.toml, committed."""
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    shutil.copy(REPO / "examples" / "plant.toml", tmp_path / "plant.toml")
    shutil.copy(REPO / "examples" / "gains.toml", tmp_path / "gains.toml")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", "plant.toml", "gains.toml")
    _git(tmp_path, "commit", "-q", "-m", "rig")
    return tmp_path


def _env() -> dict:
    """PATH with this interpreter's scripts first: the hook's entry is the installed command."""
    return {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
            "MPLBACKEND": "Agg"}


def _run_hook(repo: Path) -> subprocess.CompletedProcess:
    """The hook as pre-commit runs it: entry, the config's args (else the hook's), the staged files
    its `files` pattern matches."""
    _, configured = _config_hook()
    hook = next(h for h in HOOKS if h["id"] == configured["id"])
    assert hook["pass_filenames"] is True
    args = configured.get("args", hook.get("args", []))
    files = subprocess.run(["git", "ls-files"], cwd=repo, capture_output=True, text=True, check=True).stdout.split()
    files = [f for f in files if re.search(hook["files"], f)]
    assert files == ["gains.toml"], files
    return subprocess.run([*hook["entry"].split(), *args, *files], cwd=repo, env=_env(), capture_output=True,
                          text=True)


def test_the_hook_passes_a_good_gain_file(rig_repo):
    r = _run_hook(rig_repo)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "plant: checked against plant.toml" in r.stdout, r.stdout


def test_the_hook_fails_a_corrupted_gain_file(rig_repo):
    gains = rig_repo / "gains.toml"
    text = gains.read_text()
    edited = re.sub(r"^(k_df = )([0-9.e+-]+)$", lambda m: f"{m.group(1)}{2 * float(m.group(2))!r}", text,
                    count=1, flags=re.M)
    assert edited != text, "the shipped gain file has no k_df line to corrupt"
    gains.write_text(edited)
    r = _run_hook(rig_repo)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "FAIL  hydraulic.gains  " in r.stdout, r.stdout
    gains.write_text(text[: len(text) // 2] + "\n[[[ not toml\n")       # a torn file: unreadable
    r = _run_hook(rig_repo)
    assert r.returncode == 2, r.stdout + r.stderr


def test_the_workflow_gate_passes_in_the_rig_repository(rig_repo):
    """The workflow's check-gains step, as its shell runs it (the glob expanded), in the layout."""
    r = subprocess.run(["bash", "-euo", "pipefail", "-c", _run_step("umbilical-design check-gains")["run"]],
                       cwd=rig_repo, env=_env(), capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
