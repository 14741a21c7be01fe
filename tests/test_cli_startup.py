"""The commands that containers and operators run often (`muzero health` as every probe,
`muzero status`) start without PyTorch: importing it costs 5 s on an idle core and over a minute
on a busy host, which made every compose health check time out once (a results constant imported
from the self-play module pulled torch into every CLI start)."""

from __future__ import annotations

import subprocess
import sys

import pytest

HEAVY = ("torch", "gymnasium", "matplotlib")


@pytest.mark.parametrize("argv", [
    ["health", "--address", "127.0.0.1:1", "--timeout", "0.2"],
    ["status", "--address", "replay=127.0.0.1:1", "--timeout", "0.2"],
])
def test_probe_commands_do_not_import_heavy_modules(argv: list[str]) -> None:
    script = ("import sys\nfrom muzero_cli.main import main\n"
              f"code = main({argv!r})\n"
              f"print(code, [m for m in {HEAVY!r} if m in sys.modules])\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    code, loaded = done.stdout.strip().splitlines()[-1].split(" ", 1)
    assert code == "1", done.stdout  # nothing answers at port 1: unhealthy, not a crash
    assert loaded == "[]", f"{argv[0]} imported {loaded}"


def test_the_health_probe_imports_only_what_it_asks_with() -> None:
    """Every container runs `muzero health` every 15 s: it imports gRPC and its health stubs, not
    numpy, the config or the services' settings, which the rest of the command's parser needs
    (three times the probe's CPU: 0.6 s against 0.2 s a probe here)."""
    script = ("import sys\nfrom muzero_cli.main import main\n"
              "code = main(['health', '--address', '127.0.0.1:1', '--timeout', '0.2'])\n"
              "print(code, [m for m in ('numpy', 'yaml', 'muzero_core.config', 'services.runtime.settings')"
              " if m in sys.modules])\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "1 []", done.stdout
    usage = subprocess.run([sys.executable, "-m", "muzero_cli.main", "health", "--nosuch"],
                           capture_output=True, text=True, timeout=120)
    assert usage.returncode == 2 and "muzero health" in usage.stderr and "--nosuch" in usage.stderr


@pytest.mark.parametrize("argv", [["train", "cartpole", "--steps", "1", "--out"],
                                  ["serve", "learner", "--checkpoint-dir"]])
def test_without_torch_training_says_which_image_has_it(argv: list[str], tmp_path) -> None:
    """The services' image leaves PyTorch out: there the commands that train end with one line
    naming what is missing and where it is, exit status 2, not a traceback."""
    script = ("import sys\nsys.modules['torch'] = None  # `import torch` fails, as without it\n"
              "from muzero_cli.main import main\n"
              f"sys.exit(main({[*argv, str(tmp_path / 'out')]!r}))\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done.stderr[-2000:]
    last = done.stderr.strip().splitlines()[-1]
    what = "serve learner" if argv[0] == "serve" else "train"
    assert last.startswith(f"muzero: error: `muzero {what}` needs PyTorch"), last
    assert "muzero-ssl-search" in last and "Traceback" not in done.stderr
