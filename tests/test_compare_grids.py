"""The research script muzero_research/scripts/compare_grids.py --ablation: the final windows it reads
from run folders, the rows it compares on shared seeds, and the ablation files it refuses."""

from __future__ import annotations

from pathlib import Path

import pytest

from muzero_research.scripts import compare_grids


def _run(folder: Path, rewards: dict[int, float]) -> str:
    folder.mkdir(parents=True)
    lines = "".join(f"{step},{reward}\n" for step, reward in rewards.items())
    (folder / "eval.csv").write_text("training_step,reward\n" + lines)
    (folder / "metrics.csv").write_text("step,target_age\n10,1.0\n")
    return folder.name


def test_ablation_rows_compare_final_windows_on_the_seeds_both_rows_have(tmp_path: Path, capsys) -> None:
    base = {s: _run(tmp_path / f"base{s}", {0: -500.0, 800: 10.0 * s, 1000: 20.0 * s}) for s in range(3)}
    # the change: 100 higher in the final window on seeds 0 and 1, a seed 2 it does not have
    change = {s: _run(tmp_path / f"change{s}", {0: 900.0, 800: 10.0 * s + 100, 1000: 20.0 * s + 100})
              for s in range(2)}
    spec = {"window": 200, "rows": [{"name": "base", "change": "none", "runs": base},
                                    {"name": "more", "change": "x=1", "against": "base", "runs": change}]}
    path = tmp_path / "ablation.yaml"
    path.write_text(compare_grids.yaml.safe_dump(spec))
    compare_grids.ablation(path)
    table = capsys.readouterr().out.splitlines()
    more = next(line for line in table if line.startswith("| more |"))
    cells = [c.strip() for c in more.strip("|").split("|")]
    assert cells[2] == "100.0, 115.0"  # mean of steps 800 and 1000 (the step-0 evaluation is outside)
    assert cells[5] == "+100.0 (2)"  # against base's seeds 0 and 1 only (0.0, 15.0), not its seed 2
    # 2 of the 6 splits of the four values are as far apart (the observed one and its mirror)
    assert cells[6] == cells[7] == "0.333"


@pytest.mark.parametrize("spec, says", [
    ({"window": 1, "rows": [], "seeds": 3}, "has ['rows', 'seeds', 'window']"),
    ({"rows": []}, "needs exactly the keys window and rows"),
    ({"window": 1, "rows": [{"name": "a", "change": "", "runs": {}, "parent": "b"}]},
     "unknown keys ['parent']"),
    ({"window": 1, "rows": [{"name": "a", "runs": {}}]}, "missing keys ['change']"),
    ({"window": 1, "rows": [{"name": "a", "change": "", "runs": {}}] * 2}, "two rows are named 'a'"),
    ({"window": 1, "rows": [{"name": "a", "change": "", "runs": {}, "against": "b"}]}, "not an earlier row"),
    ({"window": 1, "rows": [{"name": "a", "change": "", "runs": {0: "absent"}}]}, "no eval.csv"),
])
def test_ablation_files_with_mistakes_are_refused_naming_them(tmp_path: Path, spec: dict, says: str) -> None:
    path = tmp_path / "ablation.yaml"
    path.write_text(compare_grids.yaml.safe_dump(spec))
    with pytest.raises(SystemExit, match=says.replace("[", r"\[").replace("]", r"\]")):
        compare_grids.read_ablation(path)


def test_a_committed_grid_without_status_csv_is_read_from_its_experiment_file(tmp_path: Path) -> None:
    """Committed grids keep experiment.yaml, not status.csv: their finished runs (eval.csv up to
    the config's last step) are found from it, an unfinished one is left out."""
    runs = []
    for seed, last in ((0, 1000), (1, 1000), (2, 600)):
        folder = tmp_path / "runs" / f"seed{seed}"
        _run(folder, {0: 0.0, last: 1.0})
        (folder / "config.yaml").write_text("env_id: LunarLander-v3\ntraining_steps: 1000\n")
        runs.append({"variant": "lg-lc", "label": "l^g + l^c", "seed": seed, "run_dir": str(folder)})
    (tmp_path / "experiment.yaml").write_text(compare_grids.yaml.safe_dump({"runs": runs}))
    found = compare_grids.runs_of(tmp_path)
    assert found == {("lg-lc", "LunarLander-v3"): {0: tmp_path / "runs" / "seed0",
                                                    1: tmp_path / "runs" / "seed1"}}
