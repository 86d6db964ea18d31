"""Saving without losing the previous file: write beside it, then rename over it."""

import contextlib
import io
import os
import pathlib
import tempfile
from collections.abc import Iterator


@contextlib.contextmanager
def atomic_destination(
    path: str | pathlib.Path | io.BufferedIOBase, suffix: str
) -> Iterator[str | pathlib.Path | io.BufferedIOBase]:
    """
    Where to write a file that must replace ``path`` all at once: a temporary file in the same folder, renamed over
    ``path`` when the ``with`` block ends without an error (``os.replace`` is atomic on POSIX and Windows), deleted when
    it raises. An interrupted save (a kill, a full disk) thus leaves the previous file intact, at worst with a hidden
    ``.<name>.*.tmp.<suffix>`` file beside it. File-like objects, and a path that is a folder (SB3 then saves beside
    it), are passed through as they are.

    :param path: the destination, as given to SB3's ``save`` / ``save_replay_buffer``
    :param suffix: the suffix SB3 adds to a path without one (``"zip"``, ``"pkl"``)
    :return: the path to write to (its name ends in ``.<suffix>``, so SB3 adds nothing)
    """
    if not isinstance(path, (str, os.PathLike)) or pathlib.Path(path).is_dir():
        yield path
        return
    final = pathlib.Path(path)
    if final.suffix == "":
        final = final.with_name(f"{final.name}.{suffix}")
    final.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=f".{final.name}.", suffix=f".tmp.{suffix}", dir=final.parent)
    os.close(descriptor)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(temporary, 0o666 & ~umask)  # the permissions of a file opened for writing, not mkstemp's 0o600
    try:
        yield pathlib.Path(temporary)
        os.replace(temporary, final)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
        raise
