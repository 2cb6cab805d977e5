"""Vectorised per-sample random draws identical to auv_sim.sensor_noise's sample_generator(seed, key).

auv_sim draws each noise sample from numpy.random.Generator(PCG64([seed, key])) (key = step index),
which costs about 20 us per sample: 6.4 M samples for 256 seeds x 25 001 steps. This module computes
the same numbers for whole arrays of (seed, key) pairs with numpy integer arithmetic:

  * SeedSequence([seed, key]) pool mixing and generate_state (O'Neill's seed_seq hash, uint32),
  * PCG64 seeding and the XSL-RR 128-bit LCG outputs (uint64 pairs for the 128-bit state),
  * Generator.random (53-bit double) and the fast path of Generator.standard_normal's 256-layer
    ziggurat. Its two tables are not public; ``ziggurat_tables`` measures them from the installed
    numpy (a PCG64 state set so its next output is a chosen 64-bit word: the scale of each layer is
    the value returned for mantissa 1, its acceptance bound is found by bisection).

Draws the ziggurat fast path would reject (about 1.2 %) are recomputed by numpy's own Generator set
to the pair's computed PCG64 state, pairs of 2**32 or more by a new Generator(PCG64([seed, key])), so every returned value equals numpy's; ``verify`` checks a
sample of pairs against numpy and the batched noise models call it before use.
"""
from __future__ import annotations

import functools
from typing import Callable

import numpy as np
from numpy.typing import NDArray

from auv_sim.sensor_noise import sample_generator

U32 = NDArray[np.uint32]
U64 = NDArray[np.uint64]

# SeedSequence constants (numpy.random.bit_generator; O'Neill's seed_seq_fe) and pool size.
_INIT_A, _MULT_A = 0x43B0D7E5, 0x931E8875
_INIT_B, _MULT_B = 0x8B51F9DD, 0x58F38DED
_MIX_L, _MIX_R = 0xCA01F9DD, 0x4973F715
_POOL = 4
_M32 = 0xFFFFFFFF
_M64 = (1 << 64) - 1
_M128 = (1 << 128) - 1
#: PCG64's default 128-bit LCG multiplier, and its two 64-bit halves.
PCG_MULTIPLIER = 0x2360ED051FC65DA44385DF649FCCF645
_MUL_HI = np.uint64(PCG_MULTIPLIER >> 64)
_MUL_LO = np.uint64(PCG_MULTIPLIER & _M64)
_LO32 = np.uint64(_M32)
_S32 = np.uint64(32)
_ONE = np.uint64(1)
_MANTISSA = (1 << 52) - 1
_INV_2_53 = 1.0 / 9007199254740992.0


def _hash_constants(count: int, init: int, mult: int) -> list[int]:
    """The data-independent multipliers of successive hashmix calls (hash_const *= mult each call)."""
    out, h = [], init
    for _ in range(count):
        value_xor = h
        h = (h * mult) & _M32
        out.append((value_xor, h))
    return out  # type: ignore[return-value]


# hashmix is called 4 times for the pool and 12 times in the mixing rounds, in a fixed order.
_HASHMIX = _hash_constants(_POOL + _POOL * (_POOL - 1), _INIT_A, _MULT_A)
_GENERATE = _hash_constants(2 * _POOL, _INIT_B, _MULT_B)


def _hashmix(value: U32, consts: tuple[int, int]) -> U32:
    x, m = consts
    v = (value ^ np.uint32(x)) * np.uint32(m)
    return v ^ (v >> np.uint32(16))


def _mix(x: U32, y: U32) -> U32:
    r = np.uint32(_MIX_L) * x - np.uint32(_MIX_R) * y
    return r ^ (r >> np.uint32(16))


def seed_state_words(seed: U32, key: U32) -> list[U64]:
    """SeedSequence([seed, key]).generate_state(4, uint64) for arrays of seeds and keys (< 2**32)."""
    zero = np.zeros_like(seed)
    calls = iter(_HASHMIX)
    pool = [_hashmix(v, next(calls)) for v in (seed, key, zero, zero)]
    for src in range(_POOL):
        for dst in range(_POOL):
            if src != dst:
                pool[dst] = _mix(pool[dst], _hashmix(pool[src], next(calls)))
    words = []
    for i, (x, m) in enumerate(_GENERATE):
        v = (pool[i % _POOL] ^ np.uint32(x)) * np.uint32(m)
        words.append((v ^ (v >> np.uint32(16))).astype(np.uint64))
    return [words[2 * j] | (words[2 * j + 1] << _S32) for j in range(4)]


def _mul_hi64(a: U64, b: np.uint64) -> U64:
    """High 64 bits of the 128-bit product a * b (32-bit limbs, each partial product exact in uint64)."""
    b_lo, b_hi = b & _LO32, b >> _S32
    a_lo, a_hi = a & _LO32, a >> _S32
    p00, p01, p10, p11 = a_lo * b_lo, a_lo * b_hi, a_hi * b_lo, a_hi * b_hi
    mid = (p00 >> _S32) + (p01 & _LO32) + (p10 & _LO32)
    return p11 + (p01 >> _S32) + (p10 >> _S32) + (mid >> _S32)


def _lcg_step(hi: U64, lo: U64, inc_hi: U64, inc_lo: U64) -> tuple[U64, U64]:
    """state * PCG_MULTIPLIER + inc (mod 2**128) on (hi, lo) uint64 pairs."""
    p_lo = lo * _MUL_LO
    p_hi = _mul_hi64(lo, _MUL_LO) + lo * _MUL_HI + hi * _MUL_LO
    n_lo = p_lo + inc_lo
    n_hi = p_hi + inc_hi + (n_lo < p_lo).astype(np.uint64)
    return n_hi, n_lo


def _xsl_rr(hi: U64, lo: U64) -> U64:
    x = hi ^ lo
    rot = hi >> np.uint64(58)
    return (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))


def seeded_states(seeds: NDArray[np.integer], keys: NDArray[np.integer]) -> tuple[U64, U64, U64, U64]:
    """(state_hi, state_lo, inc_hi, inc_lo): PCG64([seed, key])'s 128-bit state and increment after
    seeding, for arrays of seeds and keys (< 2**32)."""
    s = np.asarray(seeds, dtype=np.uint32)
    k = np.asarray(keys, dtype=np.uint32)
    v0, v1, v2, v3 = seed_state_words(s, k)
    # pcg64_set_seed: initstate = (v0, v1), inc = (initseq << 1) | 1 with initseq = (v2, v3) (high, low);
    # srandom: state = 0, step, state += initstate, step.
    inc_hi = (v2 << _ONE) | (v3 >> np.uint64(63))
    inc_lo = (v3 << _ONE) | _ONE
    hi, lo = inc_hi, inc_lo  # 0 * multiplier + inc
    lo2 = lo + v1
    hi = hi + v0 + (lo2 < lo).astype(np.uint64)
    hi, lo = _lcg_step(hi, lo2, inc_hi, inc_lo)
    return hi, lo, inc_hi, inc_lo


def outputs_from_states(states: tuple[U64, U64, U64, U64], count: int) -> U64:
    """(count, P) the next ``count`` random_raw() outputs from seeded states (the states are not changed)."""
    hi, lo, inc_hi, inc_lo = states
    out = np.empty((count, hi.size), dtype=np.uint64)
    for j in range(count):
        hi, lo = _lcg_step(hi, lo, inc_hi, inc_lo)
        out[j] = _xsl_rr(hi, lo)
    return out


def raw_outputs(seeds: NDArray[np.integer], keys: NDArray[np.integer], count: int) -> U64:
    """(count, P) the first ``count`` PCG64([seed, key]).random_raw() outputs of each pair (P pairs, < 2**32)."""
    return outputs_from_states(seeded_states(seeds, keys), count)


class _ExactFallback:
    """numpy's own Generator, set to a pair's seeded PCG64 state (2 us instead of 20 us for a new
    Generator(PCG64([seed, key]))): the exact value wherever the vectorised fast path does not apply."""

    def __init__(self) -> None:
        self.bitgen = np.random.PCG64(0)
        self.gen = np.random.Generator(self.bitgen)

    def at(self, states: tuple[U64, U64, U64, U64], i: int) -> np.random.Generator:
        hi, lo, inc_hi, inc_lo = (int(a[i]) for a in states)
        self.bitgen.state = {"bit_generator": "PCG64", "state": {"state": (hi << 64) | lo, "inc": (inc_hi << 64) | inc_lo},
                             "has_uint32": 0, "uinteger": 0}
        return self.gen


# ----------------------------------------------------------------------------------- ziggurat
@functools.cache
def ziggurat_tables() -> tuple[NDArray[np.float64], U64]:
    """(scale (256,), accept_below (256,)) of the installed numpy's float64 ziggurat, measured.

    For a 64-bit word r, numpy takes layer i = r & 0xff, sign bit (r >> 8) & 1 and mantissa
    m = (r >> 9) & (2**52 - 1), and returns +-m * scale[i] when m < accept_below[i] (else it draws
    more words). A PCG64 whose state is set so that its next output is r shows which: one step taken
    means accepted. A layer that rejects m = 1 gets accept_below 0 (always the exact fallback).
    """
    minv = pow(PCG_MULTIPLIER, -1, 1 << 128)
    inc = 1
    bitgen = np.random.PCG64(0)
    gen = np.random.Generator(bitgen)

    def probe(word: int) -> tuple[float, bool]:
        # Output of a step to state S' with high half 0 is S' itself (rotation 0): start at the preimage.
        pre = ((word - inc) * minv) & _M128
        bitgen.state = {"bit_generator": "PCG64", "state": {"state": pre, "inc": inc},
                        "has_uint32": 0, "uinteger": 0}
        value = float(gen.standard_normal())
        return value, bitgen.state["state"]["state"] == word

    scale = np.full(256, np.nan)
    bound = np.zeros(256, dtype=np.uint64)
    for layer in range(256):
        value, accepted = probe((1 << 9) | layer)
        if not accepted:
            continue
        scale[layer] = value
        _, accepted = probe((_MANTISSA << 9) | layer)
        if accepted:
            bound[layer] = np.uint64(1 << 52)
            continue
        lo, hi = 1, _MANTISSA  # accepted at lo, rejected at hi
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if probe((mid << 9) | layer)[1]:
                lo = mid
            else:
                hi = mid
        bound[layer] = np.uint64(hi)
    return scale, bound


def ziggurat_fast(words: U64) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """(value, accepted): numpy's standard_normal from one 64-bit word where the fast path accepts."""
    scale, bound = ziggurat_tables()
    layer = (words & np.uint64(0xFF)).astype(np.intp)
    negative = ((words >> np.uint64(8)) & _ONE).astype(bool)
    mantissa = (words >> np.uint64(9)) & np.uint64(_MANTISSA)
    accepted = mantissa < bound[layer]
    with np.errstate(invalid="ignore"):
        x = mantissa.astype(np.float64) * scale[layer]
    x = np.where(negative, -x, x)
    return x, accepted


def uniform_from_word(words: U64) -> NDArray[np.float64]:
    """Generator.random() from one 64-bit word: (r >> 11) * 2**-53."""
    return (words >> np.uint64(11)).astype(np.float64) * _INV_2_53


def _fits_u32(a: NDArray[np.integer]) -> NDArray[np.bool_]:
    return (a >= 0) & (a <= _M32)


def _pairs(seeds: NDArray[np.integer], keys: NDArray[np.integer]) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_]]:
    s = np.asarray(seeds, dtype=np.int64).ravel()
    k = np.asarray(keys, dtype=np.int64).ravel()
    if s.shape != k.shape:
        raise ValueError(f"seeds and keys must have the same size, got {s.shape} and {k.shape}")
    return s, k, _fits_u32(s) & _fits_u32(k)


def standard_normals(seeds: NDArray[np.integer], keys: NDArray[np.integer]) -> NDArray[np.float64]:
    """(P,) sample_generator(seed, key).standard_normal() for each pair (the paper noise draw)."""
    s, k, ok = _pairs(seeds, keys)
    states = seeded_states(np.where(ok, s, 0), np.where(ok, k, 0))
    x, accepted = ziggurat_fast(outputs_from_states(states, 1)[0])
    fallback = _ExactFallback()
    for i in np.flatnonzero(~(accepted & ok)):
        gen = fallback.at(states, i) if ok[i] else sample_generator(int(s[i]), int(k[i]))
        x[i] = gen.standard_normal()
    return x


def uniform_and_normals(seeds: NDArray[np.integer], keys: NDArray[np.integer],
                        n_normals: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """((P,), (P, n_normals)): rng.random() then rng.standard_normal(n_normals) of each pair's generator
    (the gaussian model's dropout draw and noise vector)."""
    s, k, ok = _pairs(seeds, keys)
    states = seeded_states(np.where(ok, s, 0), np.where(ok, k, 0))
    words = outputs_from_states(states, 1 + n_normals)
    u = uniform_from_word(words[0])
    x, accepted = ziggurat_fast(words[1:])
    z = np.ascontiguousarray(x.T)
    fallback = _ExactFallback()
    for i in np.flatnonzero(~(np.all(accepted, axis=0) & ok)):
        rng = fallback.at(states, i) if ok[i] else sample_generator(int(s[i]), int(k[i]))
        u[i] = rng.random()
        z[i] = rng.standard_normal(n_normals)
    return u, z


def verify(draw: Callable[[NDArray[np.int64], NDArray[np.int64]], NDArray[np.float64]],
           reference: Callable[[int, int], NDArray[np.float64] | float], seeds: NDArray[np.int64],
           keys: NDArray[np.int64]) -> None:
    """Raise RuntimeError unless ``draw`` equals ``reference(seed, key)`` bit for bit on every pair."""
    got = np.asarray(draw(seeds, keys))
    for i, (s, k) in enumerate(zip(seeds.tolist(), keys.tolist())):
        want = np.asarray(reference(s, k), dtype=np.float64)
        if not np.array_equal(np.asarray(got[i]), want):
            raise RuntimeError(f"vectorised noise draw differs from numpy's Generator at seed {s}, key {k}: "
                               f"{got[i]!r} != {want!r} (numpy's PCG64 or ziggurat changed?)")


__all__ = ["PCG_MULTIPLIER", "outputs_from_states", "raw_outputs", "seed_state_words", "seeded_states", "standard_normals", "uniform_and_normals",
           "uniform_from_word", "verify", "ziggurat_fast", "ziggurat_tables"]
