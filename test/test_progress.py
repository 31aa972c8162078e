# Copyright 2026 The leg_controller Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""A leg's phases kept as their changes (leg_controller/runtime/progress.py), pure core."""

import numpy as np
import pytest

from leg_controller.model.metrics import hold_indices
from leg_controller.runtime.progress import decode_samples, PhaseRecord, PhaseSample

pytestmark = pytest.mark.unit


def test_keeps_first_changes_and_newest_and_round_trips_as_text():
    record = PhaseRecord()
    assert record.newest is None and record.samples() == [] and record.encode() == ''
    phases = [0, 0, 0, 1, 1, 0, 0, 0]
    for k, ph in enumerate(phases):
        record.add(k, 1000 + 5 * k, ph)
    expected = [PhaseSample(0, 1000, 0), PhaseSample(3, 1015, 1), PhaseSample(5, 1025, 0),
                PhaseSample(7, 1035, 0)]
    assert record.samples() == expected
    assert record.newest == expected[-1]
    assert decode_samples(record.encode()) == expected


def test_the_changes_give_every_grid_time_the_phase_all_states_give():
    rng = np.random.default_rng(3)
    stamps = np.cumsum(rng.integers(3, 8, size=500)).astype(np.int64)
    phases = (np.cumsum(rng.random(500) < 0.05) % 2).astype(np.int64)
    record = PhaseRecord(max_changes=8)
    for k, (t, ph) in enumerate(zip(stamps, phases)):
        record.add(k, int(t), int(ph))
    kept = record.samples()
    assert len(kept) <= 9  # 8 changes and the newest
    times = np.array([s.stamp_ns for s in kept], dtype=np.int64)
    grid = np.arange(times[0], stamps[-1] + 1, 2, dtype=np.int64)
    full = phases[hold_indices(stamps, grid)]
    compact = np.array([s.phase for s in kept])[hold_indices(times, grid)]
    assert np.array_equal(full, compact)


def test_bad_text_and_bad_size_are_refused_by_name():
    with pytest.raises(ValueError, match="'3:5'"):
        decode_samples('1:2:0 3:5')
    with pytest.raises(ValueError, match='phase 0'):
        decode_samples('1:2:2')
    with pytest.raises(ValueError, match='integers'):
        decode_samples('a:2:1')
    with pytest.raises(ValueError, match='max_changes'):
        PhaseRecord(max_changes=0)
