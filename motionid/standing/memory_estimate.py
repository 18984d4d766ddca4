"""Memory of a standing identification and of a stability grid, estimated before building.

The per-node figures are lower bounds from peak resident memory of one start on the bundled
recording (10 s window, this 2-core machine, 2026-12-20; ``/usr/bin/time -f %M motionid
identify ... --nodes-per-second N --max-iter 5 --workers 1``): PD 210 MB at 501 nodes, 668 MB at
32,001 (16 KB per node, 6 parameters); NN 609 MB at 8,001 (51 KB per node, 30 parameters);
FPDTD 3.5 GB at 8,001 nodes with 0.3 s of delay (240 nodes of history: 1.7 KB per node and
delay node).
"""

from __future__ import annotations

import os

import numpy as np

from motionid.core.memory import check_memory

#: Memory of the process before any NLP is built [bytes].
BASE = 200e6
#: Per collocation node: a fixed part and a part per law parameter [bytes].
PER_NODE, PER_NODE_PARAMETER = 8e3, 1.3e3
#: Per collocation node and node of delay history [bytes].
PER_NODE_DELAY = 1.5e3
#: Arrays of the grid's size (states, RK4 stages, errors) held at once [count].
GRID_ARRAYS = 8


def identification_bytes(nodes: float, parameters: int, delay_nodes: float,
                         parallel: int = 1) -> float:
    """Bytes a standing identification needs at least: ``parallel`` starts building their NLPs
    at once, each of ``nodes`` collocation nodes (all episodes), a law with ``parameters``
    parameters and ``delay_nodes`` nodes of delay history."""
    per = PER_NODE + PER_NODE_PARAMETER * parameters + PER_NODE_DELAY * delay_nodes
    return BASE + max(1, parallel) * nodes * per


def check_identification(duration: float, nodes_per_second: float, episodes: int,
                         controller, upper: np.ndarray, starts: int,
                         workers: int | None) -> None:
    """Refuse (``MotionIdError``) an identification of ``duration`` seconds at
    ``nodes_per_second`` that cannot fit in the memory available."""
    nodes = (duration * nodes_per_second + 1) * max(1, episodes)
    delay = controller.max_delay(upper) * nodes_per_second
    parallel = min(max(1, starts), workers or os.cpu_count() or 1)
    need = identification_bytes(nodes, len(controller.parameter_names), delay, parallel)
    check_memory(need, f"nodes per second {nodes_per_second:g}",
                 f"{nodes:.3g} collocation nodes ({duration:g} s x {max(1, episodes)} "
                 f"episode(s)) in {parallel} start(s) at once")


def check_grid(points: int, n_states: int) -> None:
    """Refuse a stability grid of ``points`` values per state that cannot fit in memory."""
    size = float(points) ** n_states
    check_memory(GRID_ARRAYS * size * n_states * 8.0, f"points {points}",
                 f"{points}^{n_states} = {size:.3g} grid points")
