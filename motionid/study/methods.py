"""The methods of a study as a reader of its report needs them: how the problems were set up
and solved, and with which software.

Settings come from the plan (``study.json``: each problem's description); where problems differ
the values are listed. Software versions are those recorded when the study was planned
(``study run``), else those of the process writing the report (and the table says so).
"""

from __future__ import annotations

from importlib import metadata
from typing import Any

import pandas as pd

from motionid.walking.problem import NODE_SPACING

#: Packages whose versions a study records.
SOFTWARE = ("motionid", "casadi", "numpy", "scipy", "pandas")


def software_versions() -> dict[str, str]:
    """``{package: version}`` of Python, motionid, CasADi, IPOPT, NumPy, SciPy
    (:func:`motionid.core.provenance.software_versions`) and pandas in this process
    (``"not installed"`` where one is missing)."""
    from motionid.core.provenance import software_versions as engine_versions

    out = {k: v or "not installed" for k, v in engine_versions().items() if k != "platform"}
    for name in SOFTWARE:
        if name not in out:
            try:
                out[name] = metadata.version(name)
            except metadata.PackageNotFoundError:
                out[name] = "not installed"
    return out


def methods_table(plan: dict[str, Any]) -> pd.DataFrame:
    """Two columns, ``Setting`` and ``Value``: family, node rate, collocation scheme, low-pass
    filter, episodes and process noise, starts and seed, the IPOPT settings, the software."""
    descs = [p.get("description") or {} for p in plan.get("problems", [])]
    rows: list[tuple[str, str]] = []

    def add(setting: str, values: list[Any], unit: str = "") -> None:
        shown = [v for v in dict.fromkeys(_text(v) for v in values) if v != ""]
        if shown:
            rows.append((setting, ", ".join(shown) + (f" {unit}" if unit else "")))

    add("Family", [d.get("family", "standing") for d in descs])
    add("Collocation node rate", [d.get("nodes_per_second", 1 / NODE_SPACING
                                        if d.get("family") == "walking" else None)
                                  for d in descs], "nodes/s")
    add("Collocation scheme", [d.get("scheme") for d in descs])
    add("Low-pass filter of the angles (zero-lag 2nd-order Butterworth)",
        [(d.get("recording") or {}).get("filter_hz") for d in descs], "Hz")
    add("Episodes (1: deterministic)", [d.get("episodes", 1) for d in descs])
    add("Process noise of stochastic episodes", [d.get("process_noise") for d in descs], "N m")
    add("Random starts per problem", [p.get("starts") for p in plan.get("problems", [])])
    add("Seed of the starts", [plan.get("seed")])
    solver = [d.get("solver") or {} for d in descs]
    add("Solver", ["IPOPT through CasADi, exact Hessian" if s.get("hessian", "exact") == "exact"
                   else f"IPOPT through CasADi, {s.get('hessian')} Hessian" for s in solver])
    add("Linear solver", [s.get("linear_solver") for s in solver])
    add("MUMPS ordering (mumps_pivot_order; 6: QAMD)",
        [s.get("mumps_pivot_order") or "the law's (6; impedance 7)" for s in solver])
    add("Convergence tolerance (acceptable)",
        [f"{s['tol']:g} ({s.get('acceptable_tol', float('nan')):g})" for s in solver if "tol" in s])
    add("Iteration limit per start", [s.get("max_iter") for s in solver])
    add("Wall-time limit per start", [s.get("max_wall_time") for s in solver], "s")
    extra = [", ".join(f"{k}={v}" for k, v in (s.get("extra") or {}).items()) for s in solver]
    add("Other IPOPT options", extra)
    agreement = "objective within 5 % of the best start's"
    rows.append(("Agreeing starts", agreement))
    recorded = plan.get("software")
    versions = recorded or software_versions()
    note = "" if recorded else " (of this report; the study did not record its own)"
    rows.append(("Software" + note, ", ".join(f"{k} {v}" for k, v in versions.items())))
    return pd.DataFrame(rows, columns=["Setting", "Value"])


def _text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)
