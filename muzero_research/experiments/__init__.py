"""Experiment grids for `muzero experiment`: the presets (`paper-cartpole.yaml`,
`paper-lunarlander.yaml`), the grid reader (`grid.py`) and the results layout (`layout.py`)."""
