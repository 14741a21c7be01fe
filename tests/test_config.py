"""Config: presets carry the paper's settings; overrides are typed; bad keys are named."""

from __future__ import annotations

import dataclasses

import pytest
from cli_helpers import muzero

from muzero_core.config import SECTIONS, ConfigError, MuZeroConfig, from_dict, load_config, parse_override


def test_cartpole_preset_has_the_papers_settings() -> None:
    c = load_config("cartpole")
    assert (c.env_id, c.discount, c.td_steps, c.unroll_steps, c.state_dim) == \
        ("CartPole-v1", 0.997, 50, 10, 8)
    assert (c.batch_size, c.replay_buffer_size, c.num_simulations, c.priority_alpha) == (128, 500, 50, 0.5)
    assert (c.pb_c_init, c.pb_c_base, c.dirichlet_alpha, c.exploration_fraction) == (1.25, 19652, 0.25, 0.25)
    assert c.learning_rate(0) == pytest.approx(0.02)
    assert c.learning_rate(2000) == pytest.approx(0.02 * 0.9 ** 2)
    assert [c.temperature(s) for s in (0, 4999, 5000, 7499, 7500, 9999)] == [1.0, 1.0, 0.5, 0.5, 0.25, 0.25]
    assert (c.reconstruction_weight, c.consistency_weight, c.pretrain_steps) == (0.0, 0.0, 0)
    assert c.reanalyze and c.weight_decay == 1e-4 and c.value_loss_weight == 1.0


def test_paper_lunarlander_preset_has_the_papers_settings() -> None:
    c = load_config("paper-lunarlander")
    assert (c.env_id, c.discount, c.td_steps, c.state_dim, c.batch_size) == \
        ("LunarLander-v3", 0.999, 30, 10, 64)
    assert c.learning_rate(20000) == pytest.approx(0.005)
    assert c.temperature(12345) == 0.35 and c.replay_buffer_size == 2000 and c.hidden == (64,)
    assert (c.num_simulations, c.unroll_steps, c.lr_decay_rate, c.action_repeat) == (50, 10, 1.0, 1)


def test_overrides_are_read_as_yaml_and_typed() -> None:
    c = load_config("cartpole", ["hidden=[32, 32]", "reanalyze=false", "lr_init=1e-3",
                                 "reconstruction_weight=1", "pretrain_steps=5000"])
    assert c.hidden == (32, 32) and c.reanalyze is False and c.lr_init == 0.001
    assert c.reconstruction_weight == 1.0 and isinstance(c.reconstruction_weight, float)
    assert parse_override("visit_softmax_temperatures=[[0, 0.5]]") == \
        ("visit_softmax_temperatures", [[0, 0.5]])


@pytest.mark.parametrize(("values", "message"), [
    ({"replay_size": 3}, "unknown config key 'replay_size'"),
    ({"hidden": 16}, "config key 'hidden': expected a list"),
    ({"reanalyze": "yes"}, "config key 'reanalyze': expected true or false"),
    ({"num_envs": 0}, "config key 'num_envs': must be at least 1"),
    ({"consistency_weight": -1}, "config key 'consistency_weight': must be 0 or more"),
    ({"visit_softmax_temperatures": [[10, 1.0]]}, "config key 'visit_softmax_temperatures'"),
    ({"max_abs_return": 5000.0}, "config key 'value_support_size'"),
])
def test_bad_values_name_the_key(values: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        from_dict(values)


def test_unknown_source() -> None:
    with pytest.raises(ConfigError, match="neither a preset"):
        load_config("no-such-preset")
    with pytest.raises(ConfigError, match="key=value"):
        load_config("cartpole", ["batch_size"])


def test_round_trip_through_dict() -> None:
    c = load_config("lunarlander", ["consistency_weight=0.5"])
    assert from_dict(c.to_dict()) == c


def test_every_key_has_a_section_and_a_line_and_muzero_config_lists_them() -> None:
    fields = dataclasses.fields(MuZeroConfig)
    assert all(f.metadata["section"] in SECTIONS and f.metadata["help"] for f in fields)
    listed = muzero("config", "lunarlander", "--set", "seed=4")
    assert listed.returncode == 0, listed.stderr
    lines = listed.stdout.splitlines()
    for f in fields:
        (line,) = [x for x in lines if x.split()[:1] == [f.name]]
        assert f.metadata["help"] in line
    seed_line = next(x for x in lines if x.split()[:1] == ["seed"])
    assert "*4" in seed_line  # differs from the default: marked
    assert [x for x in lines if x and not x.startswith(" ")] == [
        f"{name}: {about}" for name, about in SECTIONS.items()]
    experimental = lines[lines.index(f"experimental: {SECTIONS['experimental']}") + 1:]
    assert {x.split()[0] for x in experimental if x.strip()} == {
        "observation_history", "max_grad_norm", "weights_average_decay", "eval_simulations"}


def test_a_config_file_may_group_its_keys_by_section(tmp_path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text("environment:\n  env_id: CartPole-v1\nagent:\n  discount: 0.95\nseed: 3\n")
    config = load_config(str(path), ["discount=0.9"])
    assert config.discount == 0.9 and config.seed == 3
    path.write_text("agent:\n  env_id: CartPole-v1\n")
    with pytest.raises(ConfigError, match="'env_id' belongs to section 'environment', not 'agent'"):
        load_config(str(path))
    path.write_text("agent:\n  discount: 0.9\ndiscount: 0.8\n")
    with pytest.raises(ConfigError, match="'discount' is given twice"):
        load_config(str(path))


def test_an_actor_never_waits_for_ever_for_its_shard() -> None:
    assert load_config("cartpole", ["shard_gone_after_s=5"]).shard_gone_after_s == 5.0
    for bad in ("inf", "0", "nan"):
        with pytest.raises(ConfigError, match="shard_gone_after_s"):
            load_config("cartpole", [f"shard_gone_after_s={bad}"])
