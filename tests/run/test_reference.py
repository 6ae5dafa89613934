"""Speed work must not change what a seeded lockstep run does: its trajectory.csv is the
same, byte for byte, as the reference in tests/reference/ (made before the speed work:
lazy sensing, PMLc answering all it has waiting, the Pillow picture).

Each row is a tick as sensed (pose, move, clearance, stall, collisions), so a reading
cast at another moment, a reply sent at another step or a different random draw shows as
a changed pose. The references were made again once, by running these same commands,
when ``min_range_m`` became the robot's clearance (the nearest sonar reading needed all
48 rays every tick): every other column stayed byte for byte what it was."""

from __future__ import annotations

from pathlib import Path

import pytest
from run.conftest import snarpy

REFERENCE = Path(__file__).resolve().parent.parent / "reference"

RUNS = {
    # the paper's agent, two processes: KL and PMLb here, PMLc and the Pioneer there
    "avoid-s3": ("run", "avoid", "--world", "walls", "--seed", "3", "--duration", "60"),
    # Pyro's Avoid brain alone, in one process
    "brain-s2": ("brain", "Avoid", "--world", "walls", "--seed", "2", "--duration", "60"),
    # the dog: another robot, other sensors, a gait at 200 Hz
    "chacha-aibo": ("run", "chacha", "--robot", "aibo", "--seed", "1"),
}


@pytest.mark.parametrize("name", sorted(RUNS))
def test_a_seeded_lockstep_run_repeats_its_reference_trajectory(name, clean_after):
    out = clean_after / name
    result = snarpy(*RUNS[name], "--out", str(out))
    assert result.returncode == 0, result.stderr
    made = (out / "trajectory.csv").read_text(encoding="utf-8").splitlines()
    reference = (REFERENCE / f"{name}.csv").read_text(encoding="utf-8").splitlines()
    assert len(made) == len(reference)
    changed = [i for i, (a, b) in enumerate(zip(made, reference, strict=True)) if a != b]
    assert not changed, f"row {changed[0]}: {made[changed[0]]!r} != {reference[changed[0]]!r}"
    assert (out / "trajectory.csv").read_bytes() == (REFERENCE / f"{name}.csv").read_bytes()
