"""Today's defaults give the recorded bits on the CPU that recorded them (tests/golden.py); other CPUs skip."""

import json

import golden
import pytest


def recorded() -> dict:
    if not golden.path().is_file():
        pytest.skip(f"no golden record for this CPU ({golden.path().name}); the tolerance tests of test_sweep cover it")
    return json.loads(golden.path().read_text())


@pytest.mark.slow
def test_a_small_exploration_and_the_grid_are_bit_for_bit_what_was_recorded():
    want = recorded()["exploration"]
    got = golden.exploration_digests()
    assert {k: got.get(k) for k in want} == want
