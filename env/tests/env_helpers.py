"""Helpers the env suite's test files import (a module of its own: every Python suite runs
in one pytest process, where the name ``conftest`` is another suite's too)."""

import importlib
import os

import pytest


def optional(module: str, reason: str):
    """``pytest.importorskip``, except under CI (``CI`` set), where every optional
    dependency is installed and a missing one must fail the run instead of skipping its
    tests quietly."""
    if os.environ.get("CI"):
        return importlib.import_module(module)
    return pytest.importorskip(module, reason=reason)


def rollout(env, seed, steps, action_seed=0):
    """(observations, rewards, terminated, infos) of a seeded rollout with seeded random actions."""
    env.action_space.seed(action_seed)
    obs, _ = env.reset(seed=seed)
    out = [(obs, None, None, None)]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        out.append((obs, r, term, info))
        if term or trunc:
            obs, _ = env.reset()
            out.append((obs, None, None, None))
    return out


def assert_same(a, b):
    assert len(a) == len(b)
    for (o1, r1, t1, i1), (o2, r2, t2, i2) in zip(a, b):
        assert o1.tobytes() == o2.tobytes()
        assert r1 == r2 and t1 == t2
        assert i1 == i2
