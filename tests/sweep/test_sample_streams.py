"""Vectorised noise draws == numpy's Generator(PCG64([seed, key])), the generator auv_sim's sensor
noise uses per sample: raw outputs, standard normals (incl. ziggurat rejections), uniform + normals."""
from __future__ import annotations

import numpy as np
import pytest

from auv_sim.sensor_noise import sample_generator
from auv_eval.sweeps import sample_streams as ss


def _pairs(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    s = rng.integers(0, 2**32, n)
    k = rng.integers(0, 2**32, n)
    edge_s = [0, 0, 1, 2**32 - 1, 7, 2**32 - 1]
    edge_k = [0, 1, 0, 0, 2**32 - 1, 2**32 - 1]
    s[:6], k[:6] = edge_s, edge_k
    return s, k


def test_raw_outputs_equal_numpy_pcg64() -> None:
    s, k = _pairs(2000)
    got = ss.raw_outputs(s, k, 4)
    want = np.array([np.random.PCG64([int(a), int(b)]).random_raw(4) for a, b in zip(s, k)]).T
    assert got.dtype == np.uint64 and got.shape == (4, 2000)
    assert np.array_equal(got, want)


def test_standard_normals_equal_the_generator_including_rejected_draws() -> None:
    s, k = _pairs(30000, seed=1)
    got = ss.standard_normals(s, k)
    want = np.array([sample_generator(int(a), int(b)).standard_normal() for a, b in zip(s, k)])
    assert np.array_equal(got, want)
    # About 1 % of first words fall outside the ziggurat's fast path: these took the exact fallback.
    _, accepted = ss.ziggurat_fast(ss.raw_outputs(s, k, 1)[0])
    assert 0.003 < 1.0 - accepted.mean() < 0.03


def test_pairs_beyond_32_bits_use_a_new_generator() -> None:
    s = np.array([2**32, 5, 2**40 + 3])
    k = np.array([1, 2**33, 7])
    want = [sample_generator(int(a), int(b)).standard_normal() for a, b in zip(s, k)]
    assert ss.standard_normals(s, k).tolist() == want


def test_uniform_then_normals_equal_the_gaussian_models_draw_order() -> None:
    s, k = _pairs(3000, seed=2)
    u, z = ss.uniform_and_normals(s, k, 12)
    for i in range(3000):
        g = sample_generator(int(s[i]), int(k[i]))
        assert g.random() == u[i]
        assert np.array_equal(g.standard_normal(12), z[i])


def test_measured_ziggurat_tables_have_numpy_layout() -> None:
    scale, bound = ss.ziggurat_tables()
    assert scale.shape == bound.shape == (256,)
    fast = bound > 0
    assert fast.sum() >= 250  # only a few layers always go to the slow path
    # A scale is x_i / 2**52 for a layer edge x_i < 8 (the normal's ziggurat ends near 3.65).
    assert np.all(scale[fast] > 0) and np.all(scale[fast] < 2.0**-49)
    assert np.all(bound <= 2**52)


def test_verify_raises_on_a_mismatch() -> None:
    s, k = np.array([3, 4]), np.array([10, 11])
    ss.verify(ss.standard_normals, lambda a, b: sample_generator(a, b).standard_normal(), s, k)
    with pytest.raises(RuntimeError, match="differs"):
        ss.verify(ss.standard_normals, lambda a, b: sample_generator(a, b + 1).standard_normal(), s, k)
