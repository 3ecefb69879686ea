"""Reading a user's file: a regular file, of bounded size, decoded as UTF-8, never blocking.

Every file a user names (a scenario, a batch config, a board, a calibration) is read through
`read_user_file`, so FIFOs, devices and sockets are refused before anything is read (opening a
FIFO for reading blocks until a writer appears: a hang), and a huge file is refused instead of
parsed (and echoed back into an error line). Parsed documents are limited in depth too
(`check_depth`): the parsers recurse, and a deeply nested file ends in a RecursionError.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any

from tagland.errors import UserError

MAX_FILE_BYTES = 1 << 20  # 1 MiB: a scenario, board or calibration is a few hundred bytes
MAX_DEPTH = 32  # nesting of tables/arrays; the deepest tagland file has 3


def read_user_file(path: str | Path, what: str = "file", max_bytes: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of a regular file, or one-line UserError naming it (missing, directory, FIFO,
    device, unreadable, larger than `max_bytes`)."""
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK)  # O_NONBLOCK: a FIFO opens at once, to be refused
    except FileNotFoundError:
        raise UserError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise UserError(f"{p}: is a directory, not a {what}") from None
    except OSError as exc:
        raise UserError(f"{p}: cannot read ({exc.strerror or exc.__class__.__name__})") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise UserError(f"{p}: is a directory, not a {what}")
        if not stat.S_ISREG(st.st_mode):
            kind = "a FIFO" if stat.S_ISFIFO(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode) else "a device"
            raise UserError(f"{p}: is {kind}, not a regular {what}")
        if st.st_size > max_bytes:
            raise UserError(f"{p}: {st.st_size} bytes, larger than the {max_bytes // 1024} KiB a {what} may hold")
        chunks, size = [], 0
        while size <= max_bytes:  # the size may grow while we read (a file being written)
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > max_bytes:
            raise UserError(f"{p}: larger than the {max_bytes // 1024} KiB a {what} may hold")
        return b"".join(chunks)
    except OSError as exc:
        raise UserError(f"{p}: cannot read ({exc.strerror or exc.__class__.__name__})") from None
    finally:
        os.close(fd)


def read_user_text(path: str | Path, what: str = "file", max_bytes: int = MAX_FILE_BYTES) -> str:
    try:
        return read_user_file(path, what, max_bytes).decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UserError(f"{path}: not UTF-8 text (byte {exc.start})") from None


def check_depth(doc: Any, source: str, limit: int = MAX_DEPTH) -> Any:
    """`doc` unchanged, or UserError if its tables/arrays nest deeper than `limit`."""
    stack = [(doc, 1)]
    while stack:
        node, depth = stack.pop()
        if isinstance(node, (dict, list)):
            if depth > limit:
                raise UserError(f"{source}: nested more than {limit} levels deep")
            stack.extend((v, depth + 1) for v in (node.values() if isinstance(node, dict) else node))
    return doc
