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

"""Shared output of the benchmarks: the table on stderr, the JSON on stdout (and a file)."""

import json
from pathlib import Path
import sys
from typing import Any, Optional


def emit(result: Any, table: str, out: Optional[Path]) -> None:
    """Print ``table`` to stderr and ``result`` as JSON to stdout (and to ``out`` if given).

    ``make bench`` captures stdout as build/bench/<name>.json, so nothing else goes there.
    """
    text = json.dumps(result, indent=2)
    print(table, file=sys.stderr)
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        with open(out, 'w', encoding='utf-8') as f:
            f.write(text + '\n')
    print(text)
