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

"""Before a graph starts: look for another one on the same domain and namespace.

Two graphs with the same ``ROS_DOMAIN_ID`` and namespace use the same topics: each leg
would hear both copies of its neighbours and each recorder would store both graphs. So the
bring-up first looks at the ROS graph from a node of its own (:func:`claim_graph`) and
refuses (:class:`GraphOccupied`) when it finds, in its namespace,

- a node with the name of one it is going to start (``leg_<ID>``, ``recorder``),
- any publisher on the state topic of a leg it is going to start, or
- the claim node of another bring-up that is starting the same legs or recorder and began
  earlier (two ``hexapod run`` started at the same moment: the later one refuses).

The claim node (``hexapod_claim_<what>_<start ns>_<pid>``) stays for the whole run, so a
graph that starts later finds this one even before its legs exist. Graphs that start
different legs (one host runs L1..L3, another R1..R3 and the recorder) do not conflict.

Discovery takes time: a new participant announces itself and the others answer within a
few tens of milliseconds on one host, but a loaded machine can take longer, and nothing can
tell "no other graph" from "not discovered yet" but waiting. So the look lasts ``wait_s``
(:data:`~leg_controller.app.options.CHECK_WAIT_S` by default; once a conflict is seen it ends
when nothing changed for :data:`SETTLE_S` and every publisher found is named, to name all
there is), spinning the graph's executor meanwhile (no sleeps). A graph killed with SIGKILL
is still listed by participants that knew it until its DDS lease ends, but a new participant
(as this check's) never hears from it, so a killed run does not block the next one.
"""

import os
from pathlib import Path
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

from leg_controller.app.options import CHECK_WAIT_S, RunError
from leg_controller.model.topology import LEGS
from leg_controller.topics import resolve, state_topic

SETTLE_S = 0.3
"""After a conflict is seen, look on until the list has not changed for this long (s)."""

UNNAMED = 'discovery has not named yet'
"""What the message says of a publisher whose node's name is not known yet.

A participant's endpoints can be discovered before the message that names its nodes
(rmw reports ``_NODE_NAME_UNKNOWN_`` meanwhile), so the look goes on while any publisher is
unnamed, to the end of ``wait_s`` at most."""

_UNKNOWN_NAMES = ('_NODE_NAME_UNKNOWN_', '_NODE_NAMESPACE_UNKNOWN_')

CLAIM_PREFIX = 'hexapod_claim_'
"""Start of the name of every bring-up's claim node."""


class GraphOccupied(RunError):
    """Another graph runs (or starts) on this domain and namespace (the message says which)."""


def claim_mask(legs: Sequence[str], recorder: bool) -> int:
    """Return the bit mask of what a bring-up starts: bit i = ``LEGS[i]``, bit 6 = recorder."""
    mask = sum(1 << LEGS.index(leg) for leg in legs)
    return mask | (1 << len(LEGS)) if recorder else mask


def claim_name(mask: int, start_ns: int, pid: int) -> str:
    """Return the claim node's name (a valid ROS node name: letters, digits, ``_``)."""
    return f'{CLAIM_PREFIX}{mask}_{start_ns}_{pid}'


def parse_claim(name: str) -> Optional[Tuple[int, int, int]]:
    """Return ``(mask, start_ns, pid)`` of a claim node's name, or None for another name."""
    if not name.startswith(CLAIM_PREFIX):
        return None
    parts = name[len(CLAIM_PREFIX):].split('_')
    if len(parts) != 3 or not all(p.isdigit() for p in parts):
        return None
    mask, start_ns, pid = (int(p) for p in parts)
    return mask, start_ns, pid


def describe_claim(mask: int) -> str:
    """Return what a claim mask says is started, e.g. ``legs L1, L2 and the recorder``."""
    legs = [leg for i, leg in enumerate(LEGS) if mask & (1 << i)]
    text = f'legs {", ".join(legs)}' if legs else 'no legs'
    return text + (' and the recorder' if mask & (1 << len(LEGS)) else '')


def conflicts(namespace: str, own: Tuple[int, int, int],
              nodes: Sequence[Tuple[str, str]],
              publishers: Dict[str, Sequence[Optional[str]]]) -> List[str]:
    """Return what in the graph conflicts with a bring-up starting ``own``, one line each.

    Args:
        namespace: the bring-up's namespace (normalised, ``''`` for the root).
        own: ``(mask, start_ns, pid)`` of the bring-up's claim (:func:`claim_mask`).
        nodes: ``(name, namespace)`` of every node seen.
        publishers: ``{absolute state topic: [full node names of its publishers]}`` for
            the legs the bring-up starts (listed only if not named as nodes already);
            ``None`` for a publisher whose node discovery has not named yet.

    """
    mask, start_ns, pid = own
    ns = namespace or '/'
    wanted = {f'leg_{leg}' for i, leg in enumerate(LEGS) if mask & (1 << i)}
    if mask & (1 << len(LEGS)):
        wanted.add('recorder')
    found: List[str] = []
    for name, node_ns in sorted(set(nodes)):
        if node_ns != ns:
            continue
        full = resolve(name, namespace)
        claim = parse_claim(name)
        if claim is not None:
            if claim[0] & mask and (claim[1], claim[2]) < (start_ns, pid):
                found.append(f'{full} (another hexapod run, pid {claim[2]}, starting '
                             f'{describe_claim(claim[0])})')
        elif name in wanted:
            found.append(full)
    named = set(found)
    for topic, names in sorted(publishers.items()):
        others = sorted(set(n for n in names if n is not None) - named)  # not named above
        unnamed = sum(1 for n in names if n is None)
        if unnamed:
            others.append(f'{unnamed} node(s) {UNNAMED}')
        if others:
            found.append(f'publishers on {topic}: {", ".join(others)}')
    return found


def _look(node: Any, namespace: str, own: Tuple[int, int, int]) -> List[str]:
    mask = own[0]
    nodes = [(n, ns) for n, ns in node.get_node_names_and_namespaces()
             if not (n == node.get_name() and ns == node.get_namespace())]
    publishers: Dict[str, Sequence[Optional[str]]] = {}
    for i, leg in enumerate(LEGS):
        if mask & (1 << i):
            topic = resolve(state_topic(leg), namespace)
            publishers[topic] = [
                None if info.node_name in _UNKNOWN_NAMES or info.node_namespace in _UNKNOWN_NAMES
                else resolve(info.node_name, info.node_namespace)
                for info in node.get_publishers_info_by_topic(topic)]
    return conflicts(namespace, own, nodes, publishers)


def claim_graph(graph: Any, *, legs: Sequence[str] = LEGS, recorder: bool = True,
                wait_s: float = CHECK_WAIT_S, created_dir: Optional[Path] = None) -> None:
    """Claim ``graph``'s domain and namespace for these legs and recorder, or refuse.

    Adds the claim node to ``graph`` (it stays until the graph ends) and looks for a
    conflict (see the module) for up to ``wait_s``; ``wait_s`` 0 skips the look (the claim
    node is still added, so that others find this graph).

    Args:
        graph: an entered :class:`~leg_controller.app.bringup.Graph`.
        legs: the legs the bring-up starts.
        recorder: whether it starts the recorder.
        wait_s: how long to look (s).
        created_dir: a directory the caller created for this run; it is removed on a
            refusal if still empty, so that the same ``--out`` works on a second try.

    Raises:
        GraphOccupied: a conflict, naming the domain, the namespace, what was found and
            how to choose another graph.

    """
    if not (wait_s >= 0.0 and wait_s < float('inf')):
        raise RunError(f'check wait {wait_s!r} s must be finite and >= 0')
    own = (claim_mask(legs, recorder), time.time_ns(), os.getpid())
    node = graph.create_node(claim_name(*own))
    namespace = graph.namespace
    found: List[str] = []

    def look() -> bool:
        found[:] = _look(node, namespace, own)
        return bool(found)

    what = 'looking for another graph on this domain and namespace'
    if wait_s > 0.0 and graph.spin_until(look, wait_s, what, check=False):
        # Discovery goes on: look on while the list changes or names a publisher whose node
        # is not named yet (at most wait_s more), so that the message names all there is.
        def changed() -> bool:
            before = list(found)
            look()
            return found != before

        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline:
            settle_s = min(SETTLE_S, max(0.0, deadline - time.monotonic()))
            if not graph.spin_until(changed, settle_s, what, check=False) \
                    and not any(UNNAMED in line for line in found):
                break
        if created_dir is not None and created_dir.is_dir() and not any(created_dir.iterdir()):
            created_dir.rmdir()
        domain = graph.context.get_domain_id()
        raise GraphOccupied(
            f'another graph runs on ROS domain {domain}, namespace {namespace or "/"}: found '
            + '; '.join(found) + ". Two graphs there would hear each other's legs and record "
            "each other's states. Stop it, or choose another graph with --domain-id N "
            '(ROS_DOMAIN_ID) or --namespace NAME')
