"""Fuzz: every loader and command answers mutated input with a clean refusal or a result.

500 seeded cases per entry point (mutators in fuzzing.py, entry points in fuzz_entries.py); a case
fails on any traceback and on any broken promise (a refused save that changed the file, no JSON
reply, no -rf file, a refusal without a message). ``bench/fuzz`` runs longer and prints the counts.
"""
import os

import pytest

import fuzz_entries as fe

CASES = 500


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    return fe.Base(str(tmp_path_factory.mktemp("fuzz")))


@pytest.fixture(autouse=True)
def no_fsync(monkeypatch):
    """Durability is what the kill tests check; here only the answers count, so skip the disk flushes."""
    monkeypatch.setattr(os, "fsync", lambda fd: None)


@pytest.mark.parametrize("name", list(fe.ENTRY_POINTS))
def test_mutated_input_never_ends_in_a_traceback(name, base):
    counts, failures = fe.run(name, CASES, seed=0, workdir=base.dir, base=base)
    assert sum(counts.values()) == CASES
    assert counts[fe.TRACEBACK] == 0 and counts[fe.BROKEN] == 0, "\n\n".join(
        f"case {i} ({outcome}):\n{detail}" for i, outcome, detail in failures)
    # the mutator reaches both sides: some inputs are refused, some still accepted
    assert counts[fe.REFUSED] >= CASES // 10 and counts[fe.ACCEPTED] >= 1, dict(counts)


def test_the_mutator_is_seeded(base):
    a = fe.run("config_tool validate", 20, seed=5, workdir=base.dir, base=base)[0]
    b = fe.run("config_tool validate", 20, seed=5, workdir=base.dir, base=base)[0]
    assert a == b
