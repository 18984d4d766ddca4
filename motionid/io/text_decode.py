"""Bytes of a text file to text: UTF-8, UTF-16 and UTF-32 (with or without a byte-order mark),
Latin-1; anything else is called binary.

Excel's "Unicode text" export and many Windows lab programs write UTF-16 (every other byte of
ASCII text is a zero byte), which a plain "zero byte means binary" test would refuse.
"""

from __future__ import annotations

import codecs
from pathlib import Path

from motionid.errors import MotionIdError

_BOMS = ((codecs.BOM_UTF32_LE, "utf-32-le"), (codecs.BOM_UTF32_BE, "utf-32-be"),
         (codecs.BOM_UTF8, "utf-8"), (codecs.BOM_UTF16_LE, "utf-16-le"),
         (codecs.BOM_UTF16_BE, "utf-16-be"))


def text_encoding(raw: bytes) -> tuple[str | None, int]:
    """The Unicode encoding of ``raw`` and the length of its byte-order mark.

    Returns ``(encoding, bom_length)``: from a byte-order mark, else UTF-16 when the zero bytes
    of the first 4 KiB all sit at odd (little-endian) or all at even (big-endian) positions and
    make up about half of them, else ``(None, 0)`` (decide between UTF-8, Latin-1 and binary).
    """
    for bom, name in _BOMS:
        if raw.startswith(bom):
            return name, len(bom)
    head = raw[:4096]
    if len(head) >= 4:
        even = head[0::2].count(0)
        odd = head[1::2].count(0)
        half = len(head) // 2
        if odd >= 0.4 * half and even == 0:
            return "utf-16-le", 0
        if even >= 0.4 * half and odd == 0:
            return "utf-16-be", 0
    return None, 0


def decode_text(path: str | Path, raw: bytes, what: str = "text") -> str:
    """Decode the bytes ``raw`` of file ``path`` (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The file (named in messages).
    raw : bytes
        Its content.
    what : str
        What the file should hold, for the message (``"CSV text"`` ...).

    Returns
    -------
    str
        The text, without a byte-order mark.

    Raises
    ------
    MotionIdError
        When the bytes are binary data or not valid in the encoding their mark names.
    """
    encoding, skip = text_encoding(raw)
    if encoding is not None:
        try:
            return raw[skip:].decode(encoding)
        except UnicodeDecodeError as exc:
            raise MotionIdError(f"{path}: looks like {encoding.upper()} text but byte "
                                f"{exc.start + skip} is not valid {encoding.upper()}") from None
    head = raw[:8192]
    controls = sum(1 for b in head if b < 32 and b not in (9, 10, 13))
    if b"\x00" in head or controls > max(2, len(head) // 100):
        raise MotionIdError(f"{path}: looks like a binary file, expected {what}")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    if sum(1 for ch in text[:8192] if 0x80 <= ord(ch) < 0xA0) > 8:
        raise MotionIdError(f"{path}: looks like a binary file, expected {what}")
    return text


def read_text_file(path: str | Path, what: str = "text") -> str:
    """The text of file ``path``; a folder, a missing, empty or binary file is a
    :class:`MotionIdError` that says which."""
    path = Path(path)
    if path.is_dir():
        raise MotionIdError(f"{path}: is a folder, expected a file holding {what}")
    if not path.is_file():
        raise MotionIdError(f"{path}: file does not exist")
    raw = path.read_bytes()
    text = decode_text(path, raw, what)
    if not text.strip():
        raise MotionIdError(f"{path}: file is empty")
    return text
