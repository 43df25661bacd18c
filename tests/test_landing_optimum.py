"""The shipped multiphase optimum of JumpLand-v0: it replays, it is what its search found, its
findings are what it does, and the RL score is measured against it."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from optimal import landing, landing_reference, landing_search


@pytest.fixture(scope="module")
def ref():
    return landing_reference.load_landing_reference()


def test_the_shipped_optimum_replays_its_figures(ref):
    # To 1e-9, not bit for bit: across CPUs numba's host-compiled code differs in the last bits
    # (measured on an AMD EPYC: 1e-14 relative; tests/test_behaviour.py).
    replayed = landing_reference.replay(ref)
    assert replayed.keys() == ref.figures.keys()
    for key, value in ref.figures.items():
        if isinstance(value, float):
            assert replayed[key] == pytest.approx(value, rel=1e-9), key
        else:
            assert replayed[key] == value, key
    assert ref.figures["end"] == "rest"
    assert ref.figures["score"] == ref.figures["return"] > 0.0


def test_the_shipped_nodes_are_the_feedback_laws_samples(ref):
    out = landing_search.episode(np.asarray(ref.z))
    # Across CPUs to 1e-8 (measured on an AMD EPYC: 1.4e-10 relative, 1.6e-11 absolute).
    np.testing.assert_allclose(out["x"], ref.x, rtol=1e-8, atol=1e-9)
    assert out["score"] == pytest.approx(ref.figures["score"], rel=1e-9)


def test_the_findings_are_what_the_optimum_does(ref):
    assert landing_reference.findings(ref.x) == ref.findings


def test_the_checks_record_every_perturbation_and_start(ref):
    c = ref.checks
    assert c["perturbations"] > 2 * landing_search.N_LAW
    assert 0 <= c["raising"] <= c["perturbations"]
    assert c["best_perturbation"][1] <= ref.figures["score"] or c["raising"] > 0
    assert len(c["multi_start"]) >= 1


def test_jumpland_scores_an_episode_against_the_multiphase_optimum(ref):
    """The optimum's excitations stepped through the scored env are 100 % of it."""
    from agents.scoring import ScoreWrapper

    trace: list = []
    landing.episode(ref.x, trace)
    env = ScoreWrapper(
        gym.make("JumpLand-v0", control_dt=landing.CONTROL_DT_S, max_episode_steps=-1)
    )
    env.reset(seed=0)
    for step in trace:
        *_, term, trunc, info = env.step(step["excitation"])
    assert term or trunc
    assert info["optimal_height"] == ref.figures["jump_height_kept"]
    assert info["fraction_of_optimal"] == pytest.approx(1.0, abs=1e-12)


def test_a_malformed_landing_reference_is_a_clear_error(tmp_path):
    bad = tmp_path / "JumpLand-v0-squat.json"
    bad.write_text(json.dumps({"x": [0.1, 0.2]}))
    with pytest.raises(ValueError, match=r"cannot read the landing reference .*JumpLand"):
        landing_reference.load_landing_reference(bad)


def test_a_search_resumed_from_its_checkpoint_ends_where_an_unbroken_one_does(tmp_path):
    import cma

    def new_es():
        return cma.CMAEvolutionStrategy(np.full(4, 0.5), 0.2, {"seed": 3, "verbose": -9})

    straight = landing.cma_search(tmp_path / "a.ckpt", new_es, _sphere, 48, workers=1)
    landing.cma_search(tmp_path / "b.ckpt", new_es, _sphere, 24, workers=1)
    resumed = landing.cma_search(tmp_path / "b.ckpt", new_es, _sphere, 48, workers=1)
    np.testing.assert_array_equal(resumed.result.xbest, straight.result.xbest)
    assert resumed.evaluations == straight.evaluations == 48


def _sphere(x) -> float:
    return float(np.sum((np.asarray(x) - 0.3) ** 2))


def test_the_excitation_figure_shades_each_phase_once(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from optimal.landing_figures import excitation_figure, phase_spans

    u = np.zeros(8)
    phases = ["propulsion"] * 3 + ["flight"] * 2 + ["landing"] * 2
    trace = [{"time": k * 0.005, "phase": p, "excitation": u, "activation": u}
             for k, p in enumerate(phases)]  # fmt: skip
    spans = phase_spans(trace)
    assert [p for p, _, _ in spans] == ["propulsion", "flight", "landing"]
    np.testing.assert_allclose([(a, b) for _, a, b in spans], [(0, 0.015), (0.015, 0.025),
                                                               (0.025, 0.035)])  # fmt: skip
    excitation_figure(plt, trace, tmp_path / "f.png", {"policy": trace})
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"


def test_only_the_default_jump_from_the_squat_has_the_optimum(ref):
    from agents.scoring import ScoreWrapper

    for kwargs, options, optimum in [
        ({}, None, ref.figures["jump_height_kept"]),
        ({}, {"start": "drop"}, None),
        ({"impact_penalty": 0.05}, None, None),
    ]:
        env = ScoreWrapper(gym.make("JumpLand-v0", **kwargs))
        env.reset(seed=0, options=options)
        assert env.score._optimum == optimum
