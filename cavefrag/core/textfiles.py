"""Reading a user's text file (a config, a measured table): UTF-8 only, one-line messages."""

from __future__ import annotations

from pathlib import Path


def read_utf8(path: str | Path, what: str, error: type[ValueError] = ValueError) -> str:
    """The text of ``path`` (a leading BOM dropped); ``error`` naming ``what``, the file and, for a
    non-UTF-8 file, the byte offset, its value and the reason."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise error(f"cannot read {what} {path}: {exc.strerror or exc}") from exc
    try:
        return data.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as exc:
        raise error(
            f"cannot read {what} {path}: not UTF-8 at byte {exc.start} "
            f"(0x{data[exc.start]:02x}, {exc.reason}); save the file as UTF-8"
        ) from exc
