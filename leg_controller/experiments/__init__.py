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


"""Experiments and tasks on top of the engine.

Open- and closed-loop walks of the MuJoCo body, the fixed tripod baseline and the
mechanism ablation. The engine (:mod:`leg_controller.sim`) knows bodies and physics, not
experiments; these modules compose it with the model and the kinematics.
"""
