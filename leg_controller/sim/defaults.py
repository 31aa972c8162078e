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


"""Defaults of the simulated body that a node table states without importing MuJoCo."""


CONTACT_FORCE_THRESHOLD_N = 0.05
"""Default contact threshold (N): a foot is in contact when its normal force exceeds this.
The ``hexapod_sim`` node's default (:data:`leg_controller.tables.HEXAPOD_SIM_SPECS`) and the
closed-loop walks' (:mod:`leg_controller.experiments.closedloop`), so both report the same."""
