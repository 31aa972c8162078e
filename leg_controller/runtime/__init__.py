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


"""Node-side pure logic, no rclpy.

Pacing, the lockstep inbox, the start gate, liveness, the bridge scheduler, the recorder
status text, multi-host planning and the run modes. Everything here is unit-tested without
ROS; the nodes in :mod:`leg_controller.nodes` only convert messages and call it.
"""
