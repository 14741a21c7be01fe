"""The research tooling, apart from the product: grids of runs (`muzero experiment`), their
tables, figures and statistics (`muzero report`), and what a trained network knows about the
endings of its games (`muzero diagnose`). It drives the product (`muzero train` subprocesses,
muzero_core for configs and checkpoints); the product never imports it, except for
muzero_cli.main, which reaches these three commands by name."""
