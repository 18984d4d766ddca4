"""What a command will write, checked before it works, and kept when writing fails after.

Every subcommand names its outputs to :func:`check_output` (a file) or :func:`check_folder`
before it reads much or solves anything, so a bad path costs a message, not an hour of solving:
a path that is an input of the same command (same resolved path or same inode) is refused, as
are a folder where a file is wanted, a file where a folder is wanted, an unknown extension, a
name longer than the file system takes and a place nothing can be created in. When writing
still fails after the work (a disk filled up meanwhile), :func:`write_or_keep` writes the text
into the temporary folder and the message says where.
"""

from __future__ import annotations

import errno
import os
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

from motionid.errors import MotionIdError

#: Longest file name component and path [bytes] where the file system does not say.
NAME_MAX, PATH_MAX = 255, 4096
#: Extensions of the figures the commands write (matplotlib picks the format by it).
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def _existing_ancestor(path: Path) -> Path:
    """The nearest folder above ``path`` (or ``path`` itself) that exists."""
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _check_length(path: Path, flag: str) -> None:
    base = _existing_ancestor(path.parent)
    try:
        name_max = os.pathconf(base, "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = NAME_MAX
    for part in path.parts:
        if len(os.fsencode(part)) > name_max:
            raise MotionIdError(f"{flag} {path}: the name {part[:24]}... is "
                                f"{len(os.fsencode(part))} bytes long; this file system takes "
                                f"at most {name_max}")
    if len(os.fsencode(str(path.absolute()))) > PATH_MAX:
        raise MotionIdError(f"{flag} {path}: the path is longer than {PATH_MAX} bytes")


def _check_creatable(path: Path, flag: str) -> None:
    """Something can be created in the folder that will hold ``path`` (tried with a probe
    file: permission bits do not tell for root, read-only mounts or virtual file systems)."""
    base = _existing_ancestor(path.parent)
    if not base.is_dir():
        raise MotionIdError(f"{flag} {path}: {base} is a file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".motionid-probe-", dir=base)
    except OSError as exc:
        raise MotionIdError(f"{flag} {path}: nothing can be written in {base} "
                            f"({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(probe)


def _same_file(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` are one file: the same resolved path, or the same inode (a hard
    link, a path through another mount)."""
    if a.resolve() == b.resolve():
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def check_output(path: str | Path, flag: str = "--output", *,
                 suffixes: Iterable[str] | None = None,
                 inputs: Iterable[str | Path | None] = ()) -> Path:
    """Check a file the command will write, before it does any work.

    Parameters
    ----------
    path : str or Path
        The output file.
    flag : str
        The option that named it, for messages (default ``"--output"``).
    suffixes : iterable of str, optional
        The extensions it may have (lower case, with the dot, e.g. ``(".json",)``).
    inputs : iterable of path
        The files the command reads; the output may be none of them (None entries are skipped).

    Returns
    -------
    Path

    Raises
    ------
    MotionIdError
        Naming ``flag`` and the path: an input file, an existing folder, another extension,
        a name too long, or a place where nothing can be created.
    """
    path = Path(path)
    if str(path) in ("", "."):
        raise MotionIdError(f"{flag}: give a file name, got {str(path)!r}")
    _check_length(path, flag)
    for source in inputs:
        if source is not None and Path(source).exists() and _same_file(path, Path(source)):
            raise MotionIdError(f"{flag} {path} is the input {source}; writing it would "
                                "overwrite the input (give another file name)")
    if path.is_dir():
        raise MotionIdError(f"{flag} {path} is a folder; give a file name")
    if suffixes is not None:
        allowed = tuple(suffixes)
        if path.suffix.lower() not in allowed:
            raise MotionIdError(f"{flag} {path}: the file must end in "
                                f"{', '.join(allowed[:-1]) + ' or ' if len(allowed) > 1 else ''}"
                                f"{allowed[-1]}, got {path.suffix or 'no extension'!r}")
    if path.exists() and not os.access(path, os.W_OK):
        raise MotionIdError(f"{flag} {path}: the file exists and is not writable")
    _check_creatable(path, flag)
    return path


def check_folder(path: str | Path, flag: str = "--output", *,
                 inputs: Iterable[str | Path | None] = ()) -> Path:
    """Check a folder the command will write into (created if absent), before any work.

    Raises
    ------
    MotionIdError
        When ``path`` is a file, an input, too long a name or in a place where nothing can be
        created.
    """
    path = Path(path)
    _check_length(path, flag)
    for source in inputs:
        if source is not None and Path(source).exists() and _same_file(path, Path(source)):
            raise MotionIdError(f"{flag} {path} is the input {source}; give another folder")
    if path.exists() and not path.is_dir():
        raise MotionIdError(f"{flag} {path} is a file; give a folder")
    _check_creatable(path / "x", flag)
    return path


def check_distinct(**paths: str | Path | None) -> None:
    """Refuse two options naming the same file (``check_distinct(output=..., plot=...)``)."""
    given = {k: Path(v) for k, v in paths.items() if v is not None}
    names = list(given)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if given[a].absolute() == given[b].absolute():
                raise MotionIdError(f"--{a} and --{b} name the same file {given[a]}")


def write_or_keep(write: Callable[[Path], Path], path: str | Path, text: Callable[[], str],
                  what: str = "result") -> Path:
    """Call ``write(path)``; if it fails with an ``OSError``, keep ``text()`` in the temporary
    folder and raise a :class:`MotionIdError` that says where.

    Parameters
    ----------
    write : callable
        Writes the output at the path it is given, returns that path.
    path : str or Path
        The output the user asked for.
    text : callable
        The content to keep (called only when writing failed).
    what : str
        What is kept, for the message (``"result"``).
    """
    try:
        return write(Path(path))
    except OSError as exc:
        fd, kept = tempfile.mkstemp(prefix=f"motionid-{Path(path).stem[:40]}-",
                                    suffix=Path(path).suffix[:8] or ".txt")
        with os.fdopen(fd, "w") as fh:
            fh.write(text())
        reason = exc.strerror or errno.errorcode.get(exc.errno or 0, str(exc))
        raise MotionIdError(f"could not write {path} ({reason}); the {what} is kept in "
                            f"{kept}") from None


def save_result(identification, args) -> Path:
    """Write an identification's result JSON at ``args.output`` with the command line
    (``args.command_line``) in its provenance; when that fails after the solve, keep it in the
    temporary folder and say where (:func:`write_or_keep`)."""
    import json

    from motionid.core.identification import write_json

    data = identification.to_dict()
    data.setdefault("provenance", {})["command"] = getattr(args, "command_line", None)
    return write_or_keep(lambda p: write_json(data, p), args.output,
                         lambda: json.dumps(data, indent=1))


def write_json_or_keep(data: dict, path: str | Path, what: str = "result") -> Path:
    """Write ``data`` as indented JSON at ``path`` (creating its folder); if that fails, keep
    it in the temporary folder and say where."""
    import json

    text = json.dumps(data, indent=1)

    def write(p: Path) -> Path:
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
        return p

    return write_or_keep(write, path, lambda: text, what)
