"""Research scripts, each runnable as `python -m muzero_research.scripts.NAME` (or by its path):
grids compared (`compare_grids`), the learning checks (`learning_check`), and what trained
LunarLander policies do at the end of their episodes (`lunarlander_outcomes`, `replay_outcomes`,
`value_by_place`)."""
