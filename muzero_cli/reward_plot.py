"""The reward curve as a PNG, from a `training_step,reward` CSV."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_curve(path: Path) -> tuple[list[float], list[float]]:
    steps, rewards = [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            steps.append(float(row["training_step"]))
            rewards.append(float(row["reward"]))
    return steps, rewards


def plot_rewards(csv_path: Path, png_path: Path, title: str) -> None:
    steps, rewards = read_curve(csv_path)
    order = sorted(range(len(steps)), key=steps.__getitem__)
    fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
    ax.plot([steps[i] for i in order], [rewards[i] for i in order], marker=".", color="tab:blue")
    ax.set_xlabel("Training steps")
    ax.set_ylabel("Total reward (greedy evaluation)")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(png_path)
    plt.close(fig)
