"""Marker maps: which of a lab's marker labels stand for the body points the angles need.

A map gives each *role* (:data:`ROLES`: ``shoulder``, ``hip``, ``knee``, ``ankle``, ``heel``,
``toe``) one or more labels. ``{s}`` in a label is the side letter (``R``/``L``); a list of
labels is averaged (Plug-in-Gait has no trochanter marker: the hip point is the mean of ASIS and
PSIS); ``A|B`` takes the first label the file has. A map file is YAML::

    # my lab's marker set
    prefix: "P01:"          # optional: put before every label (several subjects in one file)
    shoulder: "{s}SHO"
    hip: ["{s}ASI", "{s}PSI"]
    knee: "{s}KNE"
    ankle: "{s}ANK"

Built-in maps (:data:`BUILTIN`): ``hbm`` (D-Flow Human Body Model lower set, the standing
dataset: ``{s}ACR`` or ``{s}SHO``, ``{s}GTRO``, ``{s}LEK``, ``{s}LM``, ``{s}HEE``, ``{s}MT5``)
and ``plug-in-gait`` (Vicon: ``{s}SHO``, mean of ``{s}ASI`` and ``{s}PSI``, ``{s}KNE``,
``{s}ANK``, ``{s}HEE``, ``{s}TOE``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from motionid.errors import MotionIdError

ROLES = ("shoulder", "hip", "knee", "ankle", "heel", "toe")
#: Roles the standing angles need (``knee`` is optional; ``heel``/``toe`` for the feet).
NEEDED = ("shoulder", "hip", "ankle")
BUILTIN: dict[str, dict[str, tuple[str, ...]]] = {
    "hbm": {"shoulder": ("{s}ACR|{s}SHO",), "hip": ("{s}GTRO",), "knee": ("{s}LEK",),
            "ankle": ("{s}LM",), "heel": ("{s}HEE",), "toe": ("{s}MT5",)},
    "plug-in-gait": {"shoulder": ("{s}SHO",), "hip": ("{s}ASI", "{s}PSI"),
                     "knee": ("{s}KNE",), "ankle": ("{s}ANK",), "heel": ("{s}HEE",),
                     "toe": ("{s}TOE",)},
}
ALIASES = {"pig": "plug-in-gait", "plugin-gait": "plug-in-gait", "vicon": "plug-in-gait",
           "dflow": "hbm", "d-flow": "hbm"}


@dataclass(frozen=True)
class MarkerMap:
    """Roles -> labels (module docstring).

    Attributes
    ----------
    name : str
        Built-in name or the file it came from.
    roles : dict of str to tuple of str
        Label patterns per role.
    prefix : str
        Put before every label that the file does not have as it is.
    """

    name: str
    roles: dict[str, tuple[str, ...]]
    prefix: str = ""
    source: dict = field(default_factory=dict)

    def labels(self, role: str, side: str, present: list[str]) -> list[str] | None:
        """The labels of ``role`` for ``side`` that are in ``present``; None when one is
        missing (or the map has no such role)."""
        out = []
        for pattern in self.roles.get(role, ()):
            options = [p.strip().format(s=side) for p in pattern.split("|")]
            hit = next((o for c in options for o in (c, self.prefix + c) if o in present), None)
            if hit is None:
                return None
            out.append(hit)
        return out or None

    def needs(self, role: str, side: str) -> str:
        """What ``role`` asks for, as text (``"RASI and RPSI"``)."""
        return " and ".join(p.format(s=side).replace("|", " or ")
                             for p in self.roles.get(role, ()))

    def resolve(self, present: list[str], side: str, source: str = "",
                roles: tuple[str, ...] = NEEDED) -> dict[str, list[str]]:
        """Labels per role for ``side``; a role of ``roles`` that the file lacks is a
        :class:`MotionIdError` naming the labels it needs and the labels the file has."""
        out = {}
        for role in ROLES:
            hit = self.labels(role, side, present)
            if hit is not None:
                out[role] = hit
            elif role in roles:
                raise MotionIdError(
                    f"{source or 'table'}: marker map {self.name}: role {role!r} needs "
                    f"{self.needs(role, side) or '(no label)'} (side {side}), not in the file; "
                    f"its markers are {present[:40]}; give --markers hbm, plug-in-gait or a map "
                    f"file (roles: {', '.join(ROLES)})"
                )
        return out


def _from_dict(name: str, spec: dict) -> MarkerMap:
    if not isinstance(spec, dict):
        raise MotionIdError(f"marker map {name}: expected a mapping of roles to labels, got "
                            f"{type(spec).__name__}")
    prefix = spec.get("prefix", "") or ""
    if not isinstance(prefix, str):
        raise MotionIdError(f"marker map {name}: prefix must be text, got {prefix!r}")
    roles: dict[str, tuple[str, ...]] = {}
    for role, value in spec.items():
        if role == "prefix":
            continue
        if role not in ROLES:
            raise MotionIdError(f"marker map {name}: unknown role {role!r}; roles: "
                                f"{', '.join(ROLES)}")
        items = [value] if isinstance(value, str) else value
        if not isinstance(items, list | tuple) or not items or \
                not all(isinstance(v, str) and v.strip() for v in items):
            raise MotionIdError(f"marker map {name}: role {role!r} must be a label or a list "
                                f"of labels, got {value!r}")
        roles[role] = tuple(v.strip() for v in items)
    missing = [r for r in NEEDED if r not in roles]
    if missing:
        raise MotionIdError(f"marker map {name}: no label for role(s) {missing} (needed: "
                            f"{', '.join(NEEDED)})")
    return MarkerMap(name, roles, prefix)


def load_marker_map(spec: str | Path | dict) -> MarkerMap:
    """A built-in map by name (:data:`BUILTIN`, :data:`ALIASES`), a YAML file, or a dict.

    Raises
    ------
    MotionIdError
        An unknown name, a missing or unreadable file, unknown roles, labels that are not text.
    """
    if isinstance(spec, dict):
        return _from_dict("(given)", spec)
    text = str(spec).strip()
    key = ALIASES.get(text.lower(), text.lower())
    if key in BUILTIN:
        return MarkerMap(key, dict(BUILTIN[key]))
    path = Path(text)
    if path.suffix.lower() not in (".yml", ".yaml"):
        raise MotionIdError(f"--markers {text}: not a built-in map ({', '.join(BUILTIN)}) nor a "
                            f".yml file")
    if not path.is_file():
        raise MotionIdError(f"--markers {text}: file does not exist")
    import yaml

    try:
        data = yaml.safe_load(path.read_text(errors="replace"))
    except yaml.YAMLError as exc:
        raise MotionIdError(f"{path}: not valid YAML: {exc}".replace("\n", " ")) from None
    return _from_dict(str(path), data)


def guess_marker_map(present: list[str], side: str, source: str = "") -> MarkerMap:
    """The first built-in map whose needed roles the file has for ``side`` (``"R"``/``"L"``);
    none fitting is a :class:`MotionIdError` that says what each needs."""
    for name, roles in BUILTIN.items():
        m = MarkerMap(name, dict(roles))
        if all(m.labels(r, side, present) for r in NEEDED):
            return m
    needs = "; ".join(f"{n} needs " + ", ".join(MarkerMap(n, dict(r)).needs(x, side)
                                                  for x in NEEDED)
                      for n, r in BUILTIN.items())
    raise MotionIdError(f"{source or 'table'}: no built-in marker map fits ({needs}); the "
                        f"file's markers are {present[:40]}; give --markers MAP.yml")
