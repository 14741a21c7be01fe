"""run_info's code commit: the checkout's HEAD, marked when the code differs from it, and
"unknown" where the code is not a git checkout of its own."""

from __future__ import annotations

import subprocess
from pathlib import Path

from muzero_cli.run_info import code_commit, run_info


def git(root: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                          check=True).stdout.strip()


def test_the_commit_of_a_checkout_and_its_uncommitted_code(tmp_path: Path) -> None:
    (tmp_path / "muzero_core").mkdir()
    (tmp_path / "muzero_core" / "search.py").write_text("x = 1\n")
    (tmp_path / "docs").mkdir()
    git(tmp_path, "init", "-q")
    git(tmp_path, "add", ".")
    git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "first")
    head = git(tmp_path, "rev-parse", "HEAD")
    assert code_commit(tmp_path) == head
    (tmp_path / "docs" / "notes.md").write_text("results are not code\n")  # untracked, not code
    (tmp_path / "muzero_core" / "search.py").write_text("x = 2\n")
    assert code_commit(tmp_path) == head + "+uncommitted"
    git(tmp_path, "checkout", "-q", "--", "muzero_core/search.py")
    (tmp_path / "muzero_core" / "new.py").write_text("y = 2\n")  # new code, not committed
    assert code_commit(tmp_path) == head + "+uncommitted"


def test_unknown_outside_a_checkout_of_its_own(tmp_path: Path) -> None:
    assert code_commit(tmp_path) == "unknown"
    git(tmp_path, "init", "-q")
    installed = tmp_path / "lib" / "site-packages"  # a package installed inside another repository
    installed.mkdir(parents=True)
    assert code_commit(installed) == "unknown"


def test_run_info_carries_the_commit() -> None:
    info = run_info(seed=4)
    assert info["seed"] == 4 and isinstance(info["commit"], str) and info["commit"]
