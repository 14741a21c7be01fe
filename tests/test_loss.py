"""The augmented loss: plain MuZero when w_g = w_c = 0, stop-gradient on the consistency
target, masks past the episode end (absorbing states after a termination), reconstruction of
o_{t+k} from s^k, and pretraining."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import torch.nn.functional as F
from reference_maths import dynamics_step

from muzero_core.config import load_config
from muzero_core.game import GameRecord
from muzero_core.learner import Learner
from muzero_core.loss import LossWeights, batch_to_tensors, compute_loss, unroll
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_core.replay_buffer import ReplayBuffer
from muzero_core.support import scalar_to_support

K = 4


def random_batch(seed: int = 0, size: int = 24, terminated: bool = True) -> dict[str, torch.Tensor]:
    """Windows from short random games, so that many of them run past an episode's end."""
    rng = np.random.default_rng(seed)
    rb = ReplayBuffer(4, 2, max_games=50, unroll_steps=K, td_steps=3, discount=0.99, alpha=1.0,
                      beta=1.0)
    for _ in range(12):
        t = int(rng.integers(1, 9))
        rb.add_game(GameRecord(
            observations=rng.standard_normal((t + 1, 4)).astype(np.float32),
            actions=rng.integers(0, 2, t), rewards=rng.uniform(0, 2, t).astype(np.float32),
            policies=rng.dirichlet([1, 1], t).astype(np.float32),
            root_values=rng.uniform(0, 10, t).astype(np.float32), terminated=terminated,
            bootstrap_value=0.0 if terminated else float(rng.uniform(0, 10))))
    return batch_to_tensors(rb.sample_batch(size, rng))


def network(seed: int = 0) -> MuZeroNetwork:
    torch.manual_seed(seed)
    return MuZeroNetwork(NetworkShape(4, 2, 8, (16,), 5, 20))


def grads(net: MuZeroNetwork) -> dict[str, torch.Tensor]:
    return {n: (p.grad.clone() if p.grad is not None else torch.zeros_like(p))
            for n, p in net.named_parameters()}


def cross_entropy(target: torch.Tensor, logits: torch.Tensor) -> torch.Tensor:
    return -(target * F.log_softmax(logits, -1)).sum(-1)


def plain_muzero_loss(net: MuZeroNetwork, b: dict[str, torch.Tensor], value_weight: float):
    """MuZero's loss written step by step, independently of the vectorised implementation, as in
    MuZero's pseudocode: the gradient is halved only through states g produced."""
    state = net.represent(b["observations"][:, 0])
    total = torch.zeros(b["observations"].shape[0])
    for k in range(K + 1):
        if k > 0:
            state_in = state * 1.0
            if k > 1:
                state_in.register_hook(lambda g: g * 0.5)
            state, reward_logits = dynamics_step(net, state_in, b["actions"][:, k - 1])
        policy, value = net.predict(state)
        term = value_weight * cross_entropy(scalar_to_support(b["target_values"][:, k], 20), value) \
            * b["target_mask"][:, k]
        term = term + cross_entropy(b["target_policies"][:, k], policy) * b["policy_mask"][:, k]
        if k > 0:
            reward_target = scalar_to_support(b["target_rewards"][:, k], 5)
            term = term + cross_entropy(reward_target, reward_logits) * b["target_mask"][:, k]
            term.register_hook(lambda g: g / K)
        total = total + term
    return (b["weights"] * total).mean()


@pytest.mark.parametrize("terminated", [True, False])
def test_zero_weights_give_exactly_muzero(terminated: bool) -> None:
    b = random_batch(terminated=terminated)
    net = network()
    out = compute_loss(net, b, LossWeights(0.75, 0.0, 0.0))
    out.total.backward()
    ours = grads(net)
    net.zero_grad()
    reference = plain_muzero_loss(net, b, 0.75)
    reference.backward()
    assert float(out.total.detach()) == pytest.approx(float(reference.detach()), rel=1e-6)
    for name, g in grads(net).items():
        torch.testing.assert_close(ours[name], g, rtol=1e-5, atol=1e-7, msg=name)
    assert set(out.terms) == {"reward", "value", "policy", "total"}
    # and the new terms change it when switched on
    both = compute_loss(network(), b, LossWeights(0.75, 1.0, 1.0))
    assert float(both.total.detach()) > float(out.total.detach())


def test_consistency_target_receives_no_gradient() -> None:
    b = random_batch()
    obs = b["observations"].clone().requires_grad_(True)
    b = {**b, "observations": obs}
    out = compute_loss(network(), b, LossWeights(1.0, 0.0, 1.0), pretraining=True)
    out.total.backward()
    assert obs.grad[:, 1:].abs().max() == 0  # o_{t+k}, k >= 1, enter only through h's target
    assert obs.grad[:, 0].abs().max() > 0  # o_t enters through s^0, which is trained


def test_reconstruction_decodes_s_k_into_o_t_plus_k() -> None:
    b = random_batch()
    net = network()
    out = compute_loss(net, b, LossWeights(1.0, 1.0, 0.0), pretraining=True)
    with torch.no_grad():
        states, _ = unroll(net, b["observations"], b["actions"])
        expected = 0.0
        for k in range(K + 1):  # h^-1(s^k) against o_{t+k}: not s^{k-1}
            err = ((net.reconstruction(states[:, k]) - b["observations"][:, k]) ** 2).mean(-1)
            expected = expected + err * b["mask"][:, k]
        expected = expected.mean()
    assert out.terms["reconstruction"] == pytest.approx(float(expected), rel=1e-5)


@pytest.mark.parametrize("pretraining", [False, True])
def test_masks_zero_every_term_past_a_truncation(pretraining: bool) -> None:
    b = random_batch(seed=1, terminated=False)
    assert (b["mask"] == 0).any()
    torch.testing.assert_close(b["target_mask"], b["mask"])
    weights = LossWeights(1.0, 1.0, 1.0)
    net = network()
    out = compute_loss(net, b, weights, pretraining)
    out.total.backward()
    before = grads(net)
    # scramble everything at masked steps: observations, targets and the actions leading there
    gone = b["mask"] == 0
    noisy = {k: v.clone() for k, v in b.items()}
    noisy["observations"][gone] = 100.0
    noisy["target_values"][gone] = 77.0
    noisy["target_rewards"][gone] = -5.0
    noisy["target_policies"][b["policy_mask"] == 0] = torch.tensor([1.0, 0.0])
    action_gone = gone[:, 1:]
    noisy["actions"][action_gone] = 1 - noisy["actions"][action_gone]
    net.zero_grad()
    again = compute_loss(net, noisy, weights, pretraining)
    again.total.backward()
    assert float(again.total.detach()) == pytest.approx(float(out.total.detach()), rel=1e-6)
    for name, g in grads(net).items():
        torch.testing.assert_close(before[name], g, rtol=1e-5, atol=1e-7, msg=name)


def test_pretraining_uses_only_the_two_new_terms() -> None:
    b = random_batch()
    weights = LossWeights(1.0, 0.5, 2.0)
    out = compute_loss(network(), b, weights, pretraining=True)
    assert set(out.terms) == {"reconstruction", "consistency", "total"}
    expected = 0.5 * out.terms["reconstruction"] + 2.0 * out.terms["consistency"]
    assert out.terms["total"] == pytest.approx(expected, rel=1e-5)
    unit = compute_loss(network(), {**b, "weights": torch.ones_like(b["weights"])}, weights, True)
    assert float(unit.total.detach()) == pytest.approx(unit.terms["total"], rel=1e-5)
    # reward, value and policy targets do not matter while pretraining
    shuffled = {**b, "target_values": b["target_values"] * 3 + 1,
                "target_rewards": b["target_rewards"] + 2, "target_policies": b["target_policies"].flip(-1)}
    again = compute_loss(network(), shuffled, weights, True)
    assert float(again.total.detach()) == pytest.approx(float(out.total.detach()))


def test_learner_pretraining_leaves_the_prediction_heads_untouched() -> None:
    config = load_config("cartpole", ["reconstruction_weight=1", "consistency_weight=1",
                                      "pretrain_steps=3", f"unroll_steps={K}"])
    learner = Learner(config, NetworkShape(4, 2, 8, (16,), 5, 20), seed=0)
    heads = ("reward", "value", "policy")
    before = {n: p.detach().clone() for n, p in learner.network.named_parameters()}
    rng = np.random.default_rng(0)
    rb = ReplayBuffer(4, 2, 10, K, 3, 0.99, 1.0, 1.0)
    rb.add_game(GameRecord(rng.standard_normal((9, 4)).astype(np.float32), rng.integers(0, 2, 8),
                           np.ones(8, np.float32), np.full((8, 2), 0.5, np.float32),
                           np.ones(8, np.float32), True))
    for _ in range(3):
        assert learner.pretraining
        terms, priorities = learner.train_step(rb.sample_batch(16, rng))
        assert priorities is None and "value" not in terms
    for name, p in learner.network.named_parameters():
        changed = not torch.equal(before[name], p.detach())
        assert changed != name.startswith(heads), name
    assert not learner.pretraining and learner.training_step == 0
    terms, priorities = learner.train_step(rb.sample_batch(16, rng))
    assert {"reward", "value", "policy", "reconstruction", "consistency"} <= set(terms)
    assert priorities is not None and learner.training_step == 1


def test_past_a_termination_reward_and_value_are_trained_to_zero() -> None:
    """MuZero's absorbing state: after the last step of a terminated game the model must learn
    that nothing follows (reward 0, value 0); observations and policies there stay masked."""
    b = random_batch(seed=1, terminated=True)
    past = b["mask"] == 0
    assert past.any() and bool((b["target_mask"][past] == 1).all())
    assert float(b["target_values"][past].abs().max()) == 0.0
    assert float(b["target_rewards"][past].abs().max()) == 0.0
    weights = LossWeights(1.0, 1.0, 1.0)
    net = network()
    out = compute_loss(net, b, weights)
    # the observations past the end (zeros) and the uniform policies there are not trained
    noisy = {k: v.clone() for k, v in b.items()}
    noisy["observations"][past] = 100.0
    noisy["target_policies"][b["policy_mask"] == 0] = torch.tensor([1.0, 0.0])
    assert float(compute_loss(net, noisy, weights).total.detach()) == pytest.approx(
        float(out.total.detach()), rel=1e-6)
    # ...but the reward and value targets there are: other targets there change the loss
    for name in ("target_values", "target_rewards"):
        wrong = {k: v.clone() for k, v in b.items()}
        wrong[name][past] = 50.0
        assert abs(float(compute_loss(net, wrong, weights).total.detach())
                   - float(out.total.detach())) > 1e-3, name


def test_learning_rate_decay_starts_with_full_training() -> None:
    config = load_config("cartpole", ["reconstruction_weight=1", "pretrain_steps=5000"])
    assert config.learning_rate(5000) == pytest.approx(config.lr_init)  # first full-loss step
    assert config.learning_rate(6000) == pytest.approx(config.lr_init * 0.9)
    assert config.learning_rate(1000) == pytest.approx(config.lr_init * 0.9)  # pretraining's own
