"""The study file: one TOML or YAML file that describes a whole identification study.

A study is the product of its recordings (each with a body model and one or more time windows),
its controllers (each with options, bounds, episodes and a number of starts) and, for
stochastic identification, its process-noise seeds. Every combination is one identification
problem; every problem is solved from ``starts`` seeded random initial guesses.

Example (``examples/study.toml``)::

    name = "standing PD/FPD"
    output = "study-out"          # relative to this file
    starts = 4
    seed = 0

    [solver]                      # motionid.SolverOptions fields or raw IPOPT options
    max_iter = 300

    [[recordings]]
    path = "data/P*/"             # a file, a folder (excerpt layout) or a glob
    pattern = 'P(?P<participant>\\d+)T(?P<trial>\\d+)'
    mass = 70.56                  # kg  } Winter's table; or `segments = {...}` / a file
    height = 1.79                 # m   }
    window = [160, 260]           # s; or windows = [[...], [...]]

    [[controllers]]
    name = "pd"
    episodes = [1, 3]

A walking recording (``family = "walking"``, a walking CSV,
:func:`motionid.io.walking_csv.read_walking_csv`) is identified with the walking laws of
the study (``name = "foot-placement"``, whose ``options`` are the walking identification's
``init``, ``two_stage``, ``effort`` and ``smoothness``; ``name = "impedance"``, joint impedance,
whose ``options`` are the law's ``joints``, ``phases``, ``leg``, ``knots``, ``stance_split``,
``swing_split`` and ``zero_reference`` and the objective's ``weights``, a preset's name or a
table), a standing recording with the standing laws; one study may hold both.

Every error names the file, the entry and the offending key with its value.
"""

from __future__ import annotations

import glob
import math
import re
import tomllib
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from motionid.errors import MotionIdError, MotionIdWarning

_ID = re.compile(r"[^A-Za-z0-9_.-]+")
EXECUTOR_KINDS = ("local", "dask", "slurm", "pbs")


@dataclass(frozen=True)
class RecordingSpec:
    """One recording of the study (a glob entry expands into several).

    Attributes
    ----------
    id : str
        Unique name (letters, digits, ``_.-``).
    path : Path
        CSV file or excerpt folder.
    participant, trial : str
        Labels used by the report's per-participant figures.
    windows : tuple
        ``(t0, t1)`` pairs [s]; ``(None,)`` means the whole recording.
    filter_hz : float or None
        Low-pass cut-off of the angles [Hz] (None or 0: no filter).
    mass, height : float or None
        Body mass [kg] and height [m] (Winter's table; gain normalization).
    segments : dict or None
        Explicit segment parameters (``SegmentParameters`` fields, SI units).
    family : {"standing", "walking"}
        Which family's laws identify it (default standing).
    """

    id: str
    path: Path
    participant: str
    trial: str
    windows: tuple[tuple[float, float] | None, ...]
    filter_hz: float | None
    mass: float | None
    height: float | None
    segments: dict[str, float] | None
    family: str = "standing"


#: The walking laws of a study, and the walking identification settings their ``options`` take.
WALKING_LAWS = {"foot-placement": ("init", "two_stage", "effort", "smoothness"),
                "impedance": ("joints", "phases", "leg", "knots", "stance_split", "swing_split",
                              "zero_reference", "weights")}
FAMILIES = ("standing", "walking")


@dataclass(frozen=True)
class ControllerSpec:
    """One controller of the study.

    Attributes
    ----------
    label : str
        Name in tables and figures (default: the controller name).
    name : str or None
        Registered controller (``"pd"``, ``"fpd"``), or None when ``cls`` is given.
    cls : str or None
        ``"package.module:ClassName"`` of a :class:`~motionid.controllers.Controller` subclass.
    options : dict
        Keyword arguments of the controller's constructor.
    bounds : dict
        ``{parameter: [lower, upper]}`` (SI units) overriding the defaults.
    episodes : tuple of int
        Episode counts; each is a separate problem.
    starts : int
        Random starts per problem.
    """

    label: str
    name: str | None
    cls: str | None
    options: dict[str, Any]
    bounds: dict[str, tuple[float, float]]
    episodes: tuple[int, ...]
    starts: int

    @property
    def family(self) -> str:
        """The family of recordings this law identifies."""
        return "walking" if self.name in WALKING_LAWS else "standing"


@dataclass(frozen=True)
class ExecutorSpec:
    """Where the starts run.

    Attributes
    ----------
    kind : {"local", "dask", "slurm", "pbs"}
        Local worker processes, a running Dask scheduler (``scheduler``, or ``"local"`` for a
        ``LocalCluster``), or a ``dask-jobqueue`` cluster built from ``cluster``.
    workers : int or None
        Local worker processes (default: one per core); LocalCluster size.
    scheduler : str or None
        Dask scheduler address (``tcp://host:8786``) or ``"local"``.
    cluster : dict
        Keyword arguments of ``dask_jobqueue.SLURMCluster`` / ``PBSCluster``.
    jobs : int
        Batch jobs to request from SLURM/PBS.
    """

    kind: str = "local"
    workers: int | None = None
    scheduler: str | None = None
    cluster: dict[str, Any] = field(default_factory=dict)
    jobs: int = 1


@dataclass(frozen=True)
class StudySpec:
    """A validated study file (see the module docstring)."""

    name: str
    output: Path
    recordings: tuple[RecordingSpec, ...]
    controllers: tuple[ControllerSpec, ...]
    seed: int
    nodes_per_second: float
    scheme: str
    process_noise: float
    noise_seeds: tuple[int, ...]
    solver: dict[str, Any]
    executor: ExecutorSpec
    timeout: float | None
    source: Path | None = None


class _Table:
    """A mapping being validated: typed access by key, unknown keys reported at the end."""

    def __init__(self, data: Any, where: str) -> None:
        if not isinstance(data, dict):
            raise MotionIdError(f"{where}: expected a table (key = value pairs), got {data!r}")
        self.data, self.where, self.used = data, where, set()

    def get(self, key: str, kind: str, default: Any = None, required: bool = False) -> Any:
        self.used.add(key)
        if key not in self.data or self.data[key] is None:
            if required:
                raise MotionIdError(f"{self.where}: missing required key {key!r}")
            return default
        return _check(self.data[key], kind, f"{self.where}.{key}")

    def finish(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            raise MotionIdError(f"{self.where}: unknown key(s) {', '.join(map(repr, unknown))}; "
                                f"known: {', '.join(sorted(self.used))}")


def _check(v: Any, kind: str, where: str) -> Any:
    bad = MotionIdError(f"{where}: expected {kind}, got {v!r}")
    if kind == "str":
        if not isinstance(v, str) or not v:
            raise bad
        return v
    if kind == "int>=0" or kind == "int>=1":
        if isinstance(v, bool) or not isinstance(v, int) or v < int(kind[-1]):
            raise bad
        return v
    if kind == "int":
        if isinstance(v, bool) or not isinstance(v, int):
            raise bad
        return v
    if kind in ("number>0", "number>=0"):
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) \
                or (v <= 0 if kind == "number>0" else v < 0):
            raise bad
        return float(v)
    if kind == "table":
        if not isinstance(v, dict):
            raise bad
        return dict(v)
    if kind == "list":
        if not isinstance(v, list):
            raise bad
        return list(v)
    if kind == "scalar":
        if isinstance(v, bool) or not isinstance(v, str | int | float):
            raise bad
        return str(v)
    raise AssertionError(kind)


def load_study(path: str | Path, output: str | Path | None = None) -> StudySpec:
    """Read and validate a study file (``.toml``, ``.yml`` or ``.yaml``).

    Parameters
    ----------
    path : str or Path
        The study file. Relative paths inside it are relative to its folder.
    output : str or Path, optional
        Output folder overriding the file's ``output``.

    Returns
    -------
    StudySpec
    """
    path = Path(path)
    if not path.is_file():
        raise MotionIdError(f"study file {path} does not exist")
    text = path.read_text(errors="replace")
    try:
        if path.suffix.lower() == ".toml":
            data = tomllib.loads(text)
        elif path.suffix.lower() in {".yml", ".yaml"}:
            data = yaml.safe_load(text)
        else:
            raise MotionIdError(f"study file {path}: expected a .toml, .yml or .yaml file")
    except tomllib.TOMLDecodeError as exc:
        raise MotionIdError(f"study file {path}: not valid TOML: {exc}") from None
    except yaml.YAMLError as exc:
        raise MotionIdError(f"study file {path}: not valid YAML: {exc}") from None
    spec = parse_study(data, base=path.parent, where=f"study file {path}", output=output)
    return StudySpec(**{**spec.__dict__, "source": path.resolve()})


def parse_study(data: Any, base: Path, where: str = "study", output: str | Path | None = None
                ) -> StudySpec:
    """Validate an already-parsed study mapping; relative paths are taken from ``base``."""
    top = _Table(data, where)
    name = top.get("name", "str", "study")
    file_output = top.get("output", "str", required=output is None)  # checked even if overridden
    out = Path(output) if output is not None else base / file_output
    starts = top.get("starts", "int>=1", 10)
    seed = top.get("seed", "int", 0)
    nps = top.get("nodes_per_second", "number>0", 50.0)
    scheme = top.get("scheme", "str", "midpoint")
    from motionid.core.schemes import SCHEMES

    if scheme not in SCHEMES:
        raise MotionIdError(f"{where}.scheme: unknown scheme {scheme!r}; known: {', '.join(SCHEMES)}")
    noise = top.get("process_noise", "number>=0", 0.25)
    noise_seeds = tuple(_check(s, "int", f"{where}.noise_seeds[{i}]")
                        for i, s in enumerate(top.get("noise_seeds", "list", [0])))
    if not noise_seeds:
        raise MotionIdError(f"{where}.noise_seeds: give at least one seed")
    filter_hz = top.get("filter_hz", "number>=0", 6.0)
    episodes = top.get("episodes", "list" if isinstance(top.data.get("episodes"), list) else "int>=1", 1)
    solver = top.get("solver", "table", {})
    _check_solver(solver, f"{where}.solver")
    timeout = top.get("timeout", "number>0", None)
    executor = _executor(top.get("executor", "table", {}), f"{where}.executor")
    recs_raw = top.get("recordings", "list", required=True)
    ctrls_raw = top.get("controllers", "list", required=True)
    top.finish()
    if not recs_raw:
        raise MotionIdError(f"{where}.recordings: give at least one recording")
    if not ctrls_raw:
        raise MotionIdError(f"{where}.controllers: give at least one controller")
    recordings: list[RecordingSpec] = []
    for i, r in enumerate(recs_raw):
        recordings += _recordings(r, base, f"{where}.recordings[{i}]", filter_hz)
    ids = [r.id for r in recordings]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise MotionIdError(f"{where}.recordings: recording ids must be unique; repeated: {dup} "
                            "(give each entry an `id`)")
    controllers = [_controller(c, f"{where}.controllers[{i}]", starts, episodes)
                   for i, c in enumerate(ctrls_raw)]
    labels = [c.label for c in controllers]
    dup = sorted({lab for lab in labels if labels.count(lab) > 1})
    if dup:
        raise MotionIdError(f"{where}.controllers: labels must be unique; repeated: {dup} "
                            "(give each entry a `label`)")
    return StudySpec(name=name, output=out, recordings=tuple(recordings),
                     controllers=tuple(controllers), seed=seed, nodes_per_second=nps,
                     scheme=scheme, process_noise=noise, noise_seeds=noise_seeds, solver=solver,
                     executor=executor, timeout=timeout)


def _check_solver(solver: dict, where: str) -> None:
    from motionid.core.monitors import split_settings
    from motionid.core.solver import check_ipopt_options

    try:
        check_ipopt_options(split_settings(solver)[0])
    except TypeError as exc:
        raise MotionIdError(f"{where}: {exc}") from None
    except MotionIdError as exc:
        raise MotionIdError(f"{where}: {exc}") from None


def _executor(data: dict, where: str) -> ExecutorSpec:
    t = _Table(data, where)
    kind = t.get("kind", "str", "local")
    if kind not in EXECUTOR_KINDS:
        raise MotionIdError(f"{where}.kind: expected one of {', '.join(EXECUTOR_KINDS)}, got {kind!r}")
    spec = ExecutorSpec(kind=kind, workers=t.get("workers", "int>=1", None),
                        scheduler=t.get("scheduler", "str", None),
                        cluster=t.get("cluster", "table", {}), jobs=t.get("jobs", "int>=1", 1))
    t.finish()
    if kind == "dask" and spec.scheduler is None:
        raise MotionIdError(f"{where}: kind = 'dask' needs scheduler = 'tcp://HOST:PORT' (or 'local')")
    return spec


def _window(v: Any, where: str) -> tuple[float, float]:
    if not (isinstance(v, list) and len(v) == 2
            and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)):
        raise MotionIdError(f"{where}: expected [t0, t1] in seconds, got {v!r}")
    t0, t1 = float(v[0]), float(v[1])
    if not t0 < t1:
        raise MotionIdError(f"{where}: window start {t0} s must be before its end {t1} s")
    return t0, t1


def _recordings(data: Any, base: Path, where: str, filter_hz: float) -> list[RecordingSpec]:
    t = _Table(data, where)
    pattern = t.get("path", "str", required=True)
    rid = t.get("id", "str", None)
    participant = t.get("participant", "scalar", None)
    trial = t.get("trial", "scalar", None)
    regex = t.get("pattern", "str", None)
    window = t.get("window", "list", None)
    windows = t.get("windows", "list", None)
    fhz = t.get("filter_hz", "number>=0", filter_hz)
    mass = t.get("mass", "number>0", None)
    height = t.get("height", "number>0", None)
    family = t.get("family", "str", "standing")
    seg = t.data.get("segments")
    t.used.add("segments")
    t.finish()
    if family not in FAMILIES:
        raise MotionIdError(f"{where}.family: expected one of {', '.join(FAMILIES)}, got {family!r}")
    if family == "walking" and seg is not None:
        raise MotionIdError(f"{where}.segments: segment parameters are for standing recordings; "
                            "walking uses the gait model")
    if window is not None and windows is not None:
        raise MotionIdError(f"{where}: give `window` or `windows`, not both")
    wins: tuple = (None,)
    if window is not None:
        wins = (_window(window, f"{where}.window"),)
    elif windows is not None:
        if not windows:
            raise MotionIdError(f"{where}.windows: give at least one [t0, t1]")
        wins = tuple(_window(w, f"{where}.windows[{i}]") for i, w in enumerate(windows))
    segments = _segments(seg, base, f"{where}.segments")
    if segments is None and (mass is None) != (height is None):
        raise MotionIdError(f"{where}: give both `mass` (kg) and `height` (m), or `segments`")
    if segments is None and mass is not None and family == "standing":
        from motionid.plants import SegmentParameters

        try:
            segments = SegmentParameters.from_winter(height, mass).to_dict()
        except MotionIdError as exc:
            raise MotionIdError(f"{where}: {exc}") from None
    if mass is None and segments is not None:
        mass = segments["m_leg"] + segments["m_trunk"]
    rx = None
    if regex is not None:
        try:
            rx = re.compile(regex)
        except re.error as exc:
            raise MotionIdError(f"{where}.pattern: not a regular expression ({exc}): {regex!r}") from None
    full = pattern if Path(pattern).is_absolute() else str(base / pattern)
    is_glob = glob.has_magic(pattern)
    paths = sorted(Path(p) for p in glob.glob(full)) if is_glob else [Path(full)]
    if not paths:
        raise MotionIdError(f"{where}.path: {pattern!r} matches no file or folder (searched {full})")
    if not is_glob and not paths[0].exists():
        raise MotionIdError(f"{where}.path: {full} does not exist")
    out = []
    for p in paths:
        labels: dict[str, str] = {}
        if rx is not None:
            m = rx.search(p.as_posix())
            if m is None:
                raise MotionIdError(f"{where}.pattern: {regex!r} does not match {p.as_posix()}")
            labels = {k: v for k, v in m.groupdict().items() if v is not None}
        stem = p.stem if p.is_file() else p.name
        name = (f"{rid}-{stem}" if is_glob and len(paths) > 1 else rid) if rid else stem
        out.append(RecordingSpec(
            id=_ID.sub("_", name), path=p.resolve(),
            participant=str(labels.get("participant", participant if participant is not None else name)),
            trial=str(labels.get("trial", trial if trial is not None else "1")),
            windows=wins, filter_hz=(fhz or None) if family == "standing" else None, mass=mass,
            height=height, segments=segments, family=family,
        ))
    return out


def _segments(seg: Any, base: Path, where: str) -> dict[str, float] | None:
    if seg is None:
        return None
    from motionid.plants import SegmentParameters

    try:
        if isinstance(seg, str):
            p = Path(seg) if Path(seg).is_absolute() else base / seg
            return SegmentParameters.from_file(p).to_dict()
        if isinstance(seg, dict):
            missing = [n for n in SegmentParameters.names() if n not in seg]
            extra = [k for k in seg if k not in SegmentParameters.names()]
            if missing or extra:
                raise MotionIdError(f"missing {missing}, unknown {extra}")
            return SegmentParameters(**seg).to_dict()
    except MotionIdError as exc:
        raise MotionIdError(f"{where}: {exc}") from None
    raise MotionIdError(f"{where}: expected a table of segment parameters or a file name, got {seg!r}")


def _controller(data: Any, where: str, starts: int, episodes: Any) -> ControllerSpec:
    from motionid.controllers import CONTROLLERS

    t = _Table(data, where)
    name = t.get("name", "str", None)
    cls = t.get("class", "str", None)
    label = t.get("label", "str", None)
    options = t.get("options", "table", {})
    bounds_raw = t.get("bounds", "table", {})
    eps = t.data.get("episodes", episodes)
    t.used.add("episodes")
    n_starts = t.get("starts", "int>=1", starts)
    t.finish()
    if (name is None) == (cls is None):
        raise MotionIdError(f"{where}: give exactly one of `name` (one of {', '.join(CONTROLLERS)}) "
                            "or `class` ('package.module:ClassName')")
    known = [*CONTROLLERS, *WALKING_LAWS]
    if name is not None and name.lower() not in known:
        raise MotionIdError(f"{where}.name: unknown controller {name!r}; known: {', '.join(known)}")
    if cls is not None and not re.fullmatch(r"[\w.]+:\w+", cls):
        raise MotionIdError(f"{where}.class: expected 'package.module:ClassName', got {cls!r}")
    eps_list = eps if isinstance(eps, list) else [eps]
    eps_t = tuple(_check(e, "int>=1", f"{where}.episodes") for e in eps_list)
    if not eps_t:
        raise MotionIdError(f"{where}.episodes: give at least one episode count")
    bounds = {}
    for k, v in bounds_raw.items():
        if not (isinstance(v, list) and len(v) == 2
                and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)):
            raise MotionIdError(f"{where}.bounds.{k}: expected [lower, upper], got {v!r}")
        bounds[k] = (float(v[0]), float(v[1]))
    spec = ControllerSpec(label=label or (name or cls.rsplit(":", 1)[1]).lower(),
                          name=name.lower() if name else None, cls=cls, options=options,
                          bounds=bounds, episodes=eps_t, starts=n_starts)
    if spec.family == "walking":
        _check_walking_law(spec, where)
    try:  # the controller and its bounds are checked here, not in a worker hours later
        from motionid.core.bounds import resolve_bounds

        ctrl = make_study_controller(spec)
        resolve_bounds(ctrl, bounds)
    except MotionIdError as exc:
        raise MotionIdError(f"{where}: {exc}") from None
    from motionid.core.hints import hints_for

    if not hints_for(ctrl).random_starts_converge:
        from motionid.standing.nesting import nested_start_name

        warnings.warn(MotionIdWarning(
            f"{where}: {spec.label}'s random starts have not converged where measured "
            "(BENCHMARKS.md) and a study solves random starts only; identify it with "
            f"motionid identify --start-from {nested_start_name(ctrl)}.json"),
            stacklevel=2)
    return spec


def _check_walking_law(spec: ControllerSpec, where: str) -> None:
    """A walking law identifies one deterministic episode and takes only the walking
    identification's settings as options."""
    if spec.episodes != (1,):
        raise MotionIdError(f"{where}.episodes: {spec.name} identifies one deterministic episode, "
                            f"got {list(spec.episodes)}")
    allowed = WALKING_LAWS[spec.name]
    extra = sorted(set(spec.options) - set(allowed))
    if extra:
        raise MotionIdError(f"{where}.options: {spec.name} takes {', '.join(allowed)}; unknown "
                            f"{', '.join(map(repr, extra))}")


def make_study_controller(spec: ControllerSpec):
    """Instantiate the law of a :class:`ControllerSpec` (a walking law: the gait model's)."""
    import importlib

    from motionid.controllers import Controller, make_controller

    if spec.name == "impedance":
        from motionid.controllers.impedance import ImpedanceController

        law = {k: v for k, v in spec.options.items() if k != "weights"}
        if "joints" in law:
            law["joints"] = tuple(law["joints"]) if isinstance(law["joints"], list) else law["joints"]
        return ImpedanceController(**law)
    if spec.family == "walking":
        from motionid.plants.gait import GaitPlant
        from motionid.walking.reference import foot_placement_controller

        return foot_placement_controller(GaitPlant())[0]
    if spec.name is not None:
        try:
            return make_controller(spec.name, **spec.options)
        except TypeError as exc:
            raise MotionIdError(f"controller {spec.name!r} options {spec.options}: {exc}") from None
    mod, _, attr = spec.cls.partition(":")
    try:
        cls = getattr(importlib.import_module(mod), attr)
    except (ImportError, AttributeError) as exc:
        raise MotionIdError(f"controller class {spec.cls!r} cannot be imported: {exc}") from None
    if not (isinstance(cls, type) and issubclass(cls, Controller)):
        raise MotionIdError(f"controller class {spec.cls!r} is not a motionid Controller subclass")
    try:
        return cls(**spec.options)
    except TypeError as exc:
        raise MotionIdError(f"controller {spec.cls!r} options {spec.options}: {exc}") from None
