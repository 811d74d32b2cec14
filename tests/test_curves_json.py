"""The curves JSON's parts that need no compile: a Cartesian segment's knots (each value once)
give back its quintic Hermite pieces, steps of the acceleration included; the encoder refuses
what JSON has no number for, and writes numpy scalars as numbers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from trajc import writers
from trajc.cartesian import hermite
from trajc.piecewise import Piecewise

RATE = 1000.0


def hermite_curve(m: int, steps: list[int], seed: int = 0) -> Piecewise:
    """Quintic Hermite pieces through m + 1 knots at k / RATE (as a Cartesian segment's),
    accelerations stepping at the knots `steps`, seven joints."""
    rng = np.random.default_rng(seed)
    times = np.arange(m + 1) / RATE
    q = np.cumsum(rng.normal(0, 1e-3, (m + 1, 7)), axis=0)
    qd, after = rng.normal(0, 1.0, (m + 1, 7)), rng.normal(0, 5.0, (m + 1, 7))
    before = after.copy()
    before[steps] += rng.normal(0, 3.0, (len(steps), 7))
    return hermite(times, q, qd, before, after)


def document(curve: Piecewise, pieces: range) -> dict:
    return {"segments": [{"knots": writers.hermite_knots(curve, pieces)}], "duration": curve.end}


@pytest.mark.parametrize("steps", [[], [3], [1, 7, 19]])
def test_knots_give_back_the_pieces_and_list_only_the_steps(steps):
    curve = hermite_curve(20, steps)
    knots = writers.hermite_knots(curve, range(20))
    assert knots["a_before"]["index"] == steps
    assert len(knots["t"]) == len(knots["q"]) == len(knots["v"]) == len(knots["a"]) == 21
    # through the bytes: every number round-trips
    back = writers.curve_of(json.loads(writers.json_bytes(document(curve, range(20)))))
    assert np.array_equal(back.breaks, curve.breaks)
    t = np.linspace(0, curve.end, 997)
    for order in (0, 1, 2):
        scale = 1 + np.abs(curve.sample(t, order)).max()
        assert np.abs(back.sample(t, order) - curve.sample(t, order)).max() <= 1e-9 * scale
    # the left limits at the steps come back too
    assert np.allclose(back.at_ends(2), curve.at_ends(2), rtol=1e-9, atol=1e-9)


def test_knots_of_a_stretch_of_the_curve_start_at_its_first_piece():
    curve = hermite_curve(30, [12])
    knots = writers.hermite_knots(curve, range(10, 25))
    assert knots["t"] == curve.breaks[10:26].tolist()
    assert knots["q"][0] == curve.coeffs[10, :, 0].tolist()
    assert knots["a_before"]["index"] == [2]  # knot 12 of the curve, 2 of the stretch


def test_knots_refuse_pieces_above_degree_five():
    curve = Piecewise(np.array([0.0, 1.0]), np.ones((1, 2, 7)))
    with pytest.raises(ValueError, match="quintic"):
        writers.hermite_knots(curve, range(1))


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize(
    "where",
    [
        lambda x: {"a": x},
        lambda x: {"a": [1.0, 2.0, x]},
        lambda x: {"a": [[1.0], ["text", {"b": [0.0, x]}]]},
        lambda x: {"a": np.array([0.0, x])},
        lambda x: {"a": [None, np.float64(x)]},
    ],
)
def test_json_refuses_nan_and_infinities_anywhere(bad, where):
    with pytest.raises(ValueError, match="NaN or an infinity"):
        writers.json_bytes(where(bad))


def test_json_writes_numpy_scalars_as_numbers_and_ends_with_a_newline():
    text = writers.json_bytes({"a": np.float64(0.1), "b": np.int64(3), "c": [None, "x", 1e-7]})
    assert json.loads(text) == {"a": 0.1, "b": 3, "c": [None, "x", 1e-7]}
    assert text.endswith(b"}\n")
