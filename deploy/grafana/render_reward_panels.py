"""Renders the dashboard's two reward panels to a PNG from a Prometheus server's query API, with
the dashboard's own PromQL: evaluation reward by training step, and over time (with the training
step on a second axis). For a README, or a look at a run without Grafana.

    python deploy/grafana/render_reward_panels.py --prometheus http://127.0.0.1:9090 \\
        --minutes 30 --out docs/images/reward-panels.png
"""

from __future__ import annotations

import argparse
import json
import time
import urllib.parse
import urllib.request
from pathlib import Path

DASHBOARD = Path(__file__).resolve().parent / "dashboards" / "muzero.json"
PANELS = ("Evaluation reward by training step", "Evaluation reward over time")


def panel_queries(dashboard: dict = None) -> dict[str, str]:
    """legendFormat -> expr of the reward panels' targets (taken from the dashboard JSON)."""
    dashboard = dashboard or json.loads(DASHBOARD.read_text())
    queries = {}
    for panel in dashboard["panels"]:
        if panel["title"] in PANELS:
            for target in panel["targets"]:
                queries[target["legendFormat"]] = target["expr"]
    return queries


def query_range(prometheus: str, expr: str, start: float, end: float,
                step: float) -> list[tuple[float, float]]:
    """The first series of a range query, as (unix time, value) pairs."""
    params = urllib.parse.urlencode({"query": expr, "start": start, "end": end, "step": step})
    with urllib.request.urlopen(f"{prometheus.rstrip('/')}/api/v1/query_range?{params}", timeout=10) as reply:
        body = json.load(reply)
    if body["status"] != "success":
        raise RuntimeError(f"Prometheus refused {expr!r}: {body}")
    result = body["data"]["result"]
    return [(float(t), float(v)) for t, v in result[0]["values"]] if result else []


def render(prometheus: str, out: Path, start: float, end: float, step: float = 5.0,
           title: str = "MuZero: evaluation reward (from Prometheus)") -> dict[str, int]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    queries = panel_queries()
    reward = query_range(prometheus, queries["reward"], start, end, step)
    steps = query_range(prometheus, queries["training step"], start, end, step)
    if not reward or not steps:
        raise RuntimeError(f"no reward data in Prometheus between {start:.0f} and {end:.0f}")
    by_time = dict(steps)
    joined = [(by_time[t], r) for t, r in reward if t in by_time]  # Grafana's joinByField on Time
    t0 = reward[0][0]

    figure, (left, right) = plt.subplots(1, 2, figsize=(12, 4.2))
    left.plot([s for s, _ in joined], [r for _, r in joined], marker="o", markersize=3, linewidth=1.5)
    left.set(title=PANELS[0], xlabel="training step", ylabel="reward")
    left.grid(alpha=0.3)
    right.plot([(t - t0) / 60 for t, _ in reward], [r for _, r in reward], linewidth=1.5, label="reward")
    right.set(title=PANELS[1], xlabel="minutes since the first sample", ylabel="reward")
    right.grid(alpha=0.3)
    second = right.twinx()
    second.plot([(t - t0) / 60 for t, _ in steps], [s for _, s in steps], linestyle="--", color="tab:orange",
                linewidth=1.2, label="training step")
    second.set_ylabel("training step")
    lines = right.get_lines() + second.get_lines()
    right.legend(lines, [line.get_label() for line in lines], loc="upper left")
    figure.suptitle(title)
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=100)
    plt.close(figure)
    return {"reward_samples": len(reward), "training_step_samples": len(steps), "joined": len(joined)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--prometheus", default="http://127.0.0.1:9090")
    parser.add_argument("--minutes", type=float, default=60.0, help="how far back (default 60)")
    parser.add_argument("--step", type=float, default=5.0, help="seconds between points (default 5)")
    parser.add_argument("--out", type=Path, default=Path("reward-panels.png"))
    args = parser.parse_args()
    end = time.time()
    print(render(args.prometheus, args.out, end - 60 * args.minutes, end, args.step))


if __name__ == "__main__":
    main()
