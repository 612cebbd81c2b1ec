"""The one way absprob reads and writes files (maps, policies, libraries, configurations,
stored results).

Reading: regular files only (a FIFO or ``/dev/zero`` is refused before it can block or fill
the memory), at most a size bound, strict UTF-8 with the line and column of a bad byte, and
for JSON a bound on nesting and on integer literals. Text lines split on ``\\n`` and ``\\r\\n``
only; other line-breaking and control characters are reported where they stand.

Writing: the destination is checked before the work (``check_writable``), the data go to a
temporary file beside it that replaces the destination at once, and the temporary is removed
on every failure; a full disk is named as such. Only what absprob could have written is ever
replaced: a destination that exists must be a regular file, not a symbolic link, a device, a
FIFO, a socket or a folder (checked before the work and again just before the replace), and
every file a run writes is checked to lie inside its output folder (``inside``). Names that
become file names (a map's ``name``) follow one rule, ``SAFE_NAME``.

Every failure is an :class:`~absprob.errors.AbsprobError` of the caller's kind naming the file.
"""

from __future__ import annotations

import errno
import json
import os
import re
import stat
import threading
import unicodedata
from pathlib import Path
from typing import Any, BinaryIO, Callable, Iterator

from .checks import cut, lone_surrogate
from ..errors import AbsprobError, FileFormatError, Location, ParameterError, Problem, ResultsError

MiB = 1 << 20
MAX_TEXT_BYTES = 64 * MiB  # maps, policies, libraries (a 4000 x 4000 map is 16 MB)
MAX_CONFIG_BYTES = 1 * MiB
MAX_CELL_BYTES = 1024 * MiB  # a stored cell of the paper's size is a few hundred kB
MAX_JSON_DEPTH = 64  # the policy format nests 4 deep; metadata may add a few levels
MAX_INTEGER_DIGITS = 30  # JSON integers beyond this are never meaningful here
TEMPORARY_SUFFIX = ".tmp"

ErrorKind = type[FileFormatError]


class WriteError(AbsprobError, OSError):
    """A file could not be written (full disk, read-only folder, ...); nothing was left behind."""


# -- reading --------------------------------------------------------------------------------------


def read_bytes(path: str | os.PathLike, error: ErrorKind = FileFormatError, what: str = "file",
               limit: int = MAX_TEXT_BYTES) -> bytes:
    """The content of a regular file of at most ``limit`` bytes."""
    name = os.fspath(path)
    try:
        # O_NONBLOCK: opening a FIFO returns at once, so it can be refused instead of blocking
        fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise error(f"cannot read {what}: {e.strerror}", cut(name)) from None
    except ValueError:  # a NUL character: no file can have that name
        raise error(f"cannot read {what}: its name holds a NUL character", cut(name)) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file (a pipe, device or socket)"
            raise error(f"cannot read {what}: it is {kind}", name)
        if info.st_size > limit:
            raise error(f"{what} has {info.st_size} bytes, more than the {limit} bytes absprob reads", name)
        os.set_blocking(fd, True)
        chunks, total = [], 0
        while chunk := os.read(fd, 1 << 20):
            chunks.append(chunk)
            total += len(chunk)
            if total > limit:  # the file grew while being read
                raise error(f"{what} has more than the {limit} bytes absprob reads", name)
        return b"".join(chunks)
    except OSError as e:
        raise error(f"cannot read {what}: {e.strerror}", name) from None
    finally:
        os.close(fd)


def decode(data: bytes, path: str, error: ErrorKind = FileFormatError, what: str = "file", bom: bool = False) -> str:
    """Strict UTF-8 (an optional byte-order mark dropped); a bad byte is located by line and column."""
    if bom and data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        start = data.rfind(b"\n", 0, e.start) + 1
        column = len(data[start:e.start].decode("utf-8", errors="replace")) + 1
        raise error([Problem(Location(path, line, column),
                             f"{what} is not UTF-8 text: byte 0x{data[e.start]:02x} ({e.reason})")]) from None


def read_text(path: str | os.PathLike, error: ErrorKind = FileFormatError, what: str = "file",
              limit: int = MAX_TEXT_BYTES, bom: bool = False) -> str:
    return decode(read_bytes(path, error, what, limit), os.fspath(path), error, what, bom)


def split_lines(text: str) -> list[str]:
    """Lines split on ``\\n`` and ``\\r\\n`` only (``str.splitlines`` also splits on U+0085,
    U+2028, form feed, ... which shifts every later line number)."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return [line[:-1] if line.endswith("\r") else line for line in lines]


def is_control(ch: str) -> bool:
    """A control or line-separator character other than tab."""
    return ch != "\t" and unicodedata.category(ch) in ("Cc", "Zl", "Zp")


def is_invisible(ch: str) -> bool:
    """A blank other than space and tab (no-break space, ideographic space, ...) or an invisible
    format character (zero-width space, joiners, a stray byte-order mark); control characters
    are :func:`is_control`'s."""
    return ch not in " \t" and not is_control(ch) and (ch.isspace() or unicodedata.category(ch) == "Cf")


def invisible_characters(line: str) -> Iterator[tuple[int, str]]:
    """(1-based column, description) of each :func:`is_invisible` character: they look like a
    separator, or like nothing, where they stand."""
    for column, ch in enumerate(line, 1):
        if is_invisible(ch):
            kind = "blank" if ch.isspace() else "invisible character"
            yield column, f"{kind} U+{ord(ch):04X} ({unicodedata.name(ch, 'unnamed')}): only spaces and tabs separate words"


def control_characters(line: str) -> Iterator[tuple[int, str]]:
    """(1-based column, description) of each control or line-separator character but tab."""
    for column, ch in enumerate(line, 1):
        if is_control(ch):
            name = unicodedata.name(ch, "")
            yield column, f"control character U+{ord(ch):04X}" + (f" ({name})" if name else "")


def load_json(path: str | os.PathLike, error: ErrorKind = FileFormatError, what: str = "file",
              limit: int = MAX_TEXT_BYTES) -> Any:
    """A JSON file, refusing duplicate keys, nesting deeper than MAX_JSON_DEPTH and integer
    literals longer than MAX_INTEGER_DIGITS, each with its place in the file."""
    name = os.fspath(path)
    return parse_json(read_text(name, error, what, limit), name, error)


def parse_json(text: str, path: str, error: ErrorKind = FileFormatError) -> Any:
    def big_integer(digits: str) -> int:
        if len(digits.lstrip("-")) > MAX_INTEGER_DIGITS:
            offset = text.find(digits)
            raise error([Problem(_location(text, path, offset), f"an integer literal of {len(digits.lstrip('-'))} "
                                 f"digits (at most {MAX_INTEGER_DIGITS} are read)")])
        return int(digits)

    def unique(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, value in pairs:
            if key in out:
                raise error(f"key {key[:80]!r} appears twice in one JSON object", path)
            out[key] = value
        return out

    try:
        data = json.loads(text, object_pairs_hook=unique, parse_int=big_integer)
    except json.JSONDecodeError as e:
        raise error([Problem(Location(path, e.lineno, e.colno), f"not valid JSON: {e.msg}")]) from None
    except RecursionError:
        data = None
    # nesting is at most the number of opening brackets: most texts need no walk of the data
    if data is None or (text.count("[") + text.count("{") > MAX_JSON_DEPTH and _depth_exceeds(data, MAX_JSON_DEPTH)):
        offset = _deep_offset(text, MAX_JSON_DEPTH)
        if offset is not None:
            raise error([Problem(_location(text, path, offset), f"JSON nested more than {MAX_JSON_DEPTH} deep")])
    if "\\u" in text and (escape := _SURROGATE_ESCAPE.search(text)) and (where := _lone_surrogate(data)) is not None:
        raise error([Problem(_location(text, path, escape.start()), f"the string at {where} holds a lone surrogate "
                             f"({escape.group()}): it is not Unicode text")])
    return data


# a \uD800-\uDFFF escape that is not half of a pair (a pair decodes to one code point beyond U+FFFF)
_SURROGATE_ESCAPE = re.compile(r"\\u[dD][89abAB][0-9a-fA-F]{2}(?!\\u[dD][c-fC-F][0-9a-fA-F]{2})"
                               r"|(?<!\\u[dD][89abAB][0-9a-fA-F]{2})\\u[dD][c-fC-F][0-9a-fA-F]{2}")


def _lone_surrogate(data: Any) -> str | None:
    """Where in the data (``metadata.planner``, ``policies[0]``) a string or key holds a lone
    surrogate (only reached when the text has such an escape: a cheap test first)."""
    stack: list[tuple[Any, str]] = [(data, "")]
    while stack:
        value, where = stack.pop()
        if isinstance(value, str):
            if lone_surrogate(value) >= 0:
                return where or "the top"
        elif isinstance(value, dict):
            for key, item in value.items():
                name = f"{where}.{cut(json.dumps(key)[1:-1])}".lstrip(".")  # escaped: one printable line
                if lone_surrogate(key) >= 0:
                    return f"{name} (a key)"
                stack.append((item, name))
        elif isinstance(value, list):
            stack.extend((item, f"{where}[{i}]") for i, item in enumerate(value))
    return None


def _depth_exceeds(data: Any, limit: int) -> bool:
    """Whether a list or object sits deeper than ``limit`` (the top value at depth 1); level by
    level, holding only the containers (a policy's thousands of numbers are looked at once)."""
    level = [data] if isinstance(data, (dict, list)) else []
    depth = 1
    while level:
        if depth > limit:
            return True
        below: list[Any] = []
        for value in level:
            below.extend(v for v in (value.values() if isinstance(value, dict) else value) if isinstance(v, (dict, list)))
        level, depth = below, depth + 1
    return False


def _deep_offset(text: str, limit: int) -> int | None:
    """Offset of the first bracket that opens level limit+1 (strings skipped)."""
    depth, in_string, escaped = 0, False, False
    for i, ch in enumerate(text):
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > limit:
                return i
        elif ch in "]}":
            depth -= 1
    return None


def _location(text: str, path: str, offset: int) -> Location:
    if offset < 0:
        return Location(path)
    line = text.count("\n", 0, offset) + 1
    return Location(path, line, offset - (text.rfind("\n", 0, offset) + 1) + 1)


# -- writing --------------------------------------------------------------------------------------

SAFE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}")
"""Names that become file names (a map's ``name``): ASCII letters, digits, ``_``, ``-`` and
``.``, not starting with ``.`` or ``-``, at most 64 characters; so never a path, a hidden file,
an option or an invisible character."""


def name_problem(name: str) -> str | None:
    """Why ``name`` breaks :data:`SAFE_NAME`, or None when it follows it."""
    if SAFE_NAME.fullmatch(name):
        return None
    if not name:
        why = "it is empty"
    elif "/" in name or "\\" in name:
        why = "it contains a path separator"
    elif name.startswith((".", "-")):
        why = f"it starts with {name[0]!r}"
    elif len(name) > 64:
        why = f"it has {len(name)} characters"
    else:
        bad = next(ch for ch in name if not re.fullmatch(r"[A-Za-z0-9_.-]", ch))
        why = f"it contains {bad!r} (U+{ord(bad):04X})"
    return (f"name {name[:80]!r} is not a safe file name ({why}): use at most 64 ASCII letters, digits, "
            "'_', '-' or '.', not starting with '.' or '-'")


def _not_ours(name: str) -> str | None:
    """Why an existing ``name`` must not be replaced (None: missing, or a regular file)."""
    try:
        info = os.lstat(name)
    except FileNotFoundError:
        return None
    except OSError as e:
        return f"cannot be examined ({e.strerror})"
    if stat.S_ISLNK(info.st_mode):
        return "is a symbolic link (absprob replaces regular files only; give the link's target or another name)"
    if stat.S_ISDIR(info.st_mode):
        return "is a folder; give a file name"
    if not stat.S_ISREG(info.st_mode):
        kind = {stat.S_IFCHR: "a character device", stat.S_IFBLK: "a block device", stat.S_IFIFO: "a FIFO",
                stat.S_IFSOCK: "a socket"}.get(stat.S_IFMT(info.st_mode), "not a regular file")
        return f"is {kind}, not a regular file (absprob replaces regular files only)"
    return None


def check_replaceable(root: str | os.PathLike, names: tuple[str, ...], folders: tuple[str, ...] = ()) -> None:
    """Before any work: none of the files ``names`` (relative to the folder ``root``) that
    exist is something :func:`atomic_write` would refuse at the end, and none of ``folders``
    is a link or other than a folder (what is written inside would land elsewhere)."""
    if not os.path.isdir(root):  # nothing there yet (or not a folder: the caller's own error)
        return
    for folder in folders:
        path = os.path.join(root, folder)
        if os.path.islink(path):
            raise WriteError(f"cannot write into {path}: it is a symbolic link (a run writes only inside its output folder)")
        if os.path.lexists(path) and not os.path.isdir(path):
            raise ResultsError("a file stands where absprob keeps a folder: move it away, or choose another --out", path)
    for name in names:
        path = os.path.join(root, name)
        if (why := _not_ours(path)) is not None:
            raise WriteError(f"cannot write {path}: it {why}")


def check_folder(path: str | os.PathLike, option: str) -> None:
    """Before any work: an output folder is named, and is a folder (or does not exist yet)."""
    name = os.fspath(path)
    if not name:
        raise ParameterError(f"{option} is empty; give a folder name ('.' for the current folder)")
    if os.path.lexists(name) and not os.path.isdir(name):
        raise ParameterError(f"{option} {name} exists and is not a folder")


def inside(root: str | os.PathLike, path: str | os.PathLike) -> Path:
    """``path`` itself when it lies inside the folder ``root`` (compared as written, after
    ``..`` is resolved; links the user made inside are not followed); otherwise WriteError.
    Every path a run builds from its inputs' names goes through this before it is written."""
    base = os.path.normpath(os.path.abspath(root))
    target = os.path.normpath(os.path.abspath(path))
    if target != base and os.path.commonpath([base, target]) != base:
        raise WriteError(f"refusing to write {os.fspath(path)}: it is outside the output folder {os.fspath(root)}")
    return Path(path)


def check_writable(path: str | os.PathLike, option: str) -> None:
    """Before any work: refuse an empty name, a destination that exists and is not a regular
    file (a folder, device, FIFO, socket or symbolic link), or whose folder is missing or
    cannot take a new file (read-only, no permission)."""
    name = os.fspath(path)
    if not name:
        raise ParameterError(f"{option} is empty; give a file name")
    if name.endswith(("/", os.sep)):
        raise ParameterError(f"{option} {cut(name)} ends with a slash, so it names a folder: give a file name")
    if name == "-":
        raise ParameterError(f"{option} -: absprob writes files, not standard output; give a file name "
                             "(./- for a file named '-')")
    folder = os.path.dirname(os.path.abspath(name))
    if (why := _not_ours(name)) is not None:
        raise ParameterError(f"{option} {name} {why}")
    if not os.path.isdir(folder):
        raise ParameterError(f"{option} {name}: folder {folder} does not exist")
    probe = os.path.join(folder, f".absprob-probe.{os.getpid()}.{threading.get_ident()}{TEMPORARY_SUFFIX}")
    try:
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
    except OSError as e:
        raise ParameterError(f"{option} {name}: cannot write in folder {folder} ({e.strerror})") from None
    try:
        os.remove(probe)
    except OSError:
        pass


def temporary_path(path: str | os.PathLike) -> Path:
    path = Path(path)
    return path.with_name(f".{path.name}.{os.getpid()}.{threading.get_ident()}{TEMPORARY_SUFFIX}")


def atomic_write(path: str | os.PathLike, data: bytes | str | Callable[[BinaryIO], None], sync: bool = True) -> None:
    """Write ``data`` (bytes, text, or a function writing into a binary file) to ``path`` at
    once: readers see the old file or the new one, never part of it. The temporary is made,
    renamed and (on failure) removed through one handle on the folder, so a folder renamed
    meanwhile ends with the whole file or nothing, never a stray temporary."""
    if not os.fspath(path):
        raise WriteError("cannot write a file of an empty name")
    path = Path(path)
    if (why := _not_ours(os.fspath(path))) is not None:
        raise WriteError(f"cannot write {path}: it {why}")
    tmp = temporary_path(path)
    if not _DIR_FD:
        _write_then_rename(path, tmp, data, sync, None)
        return
    try:
        folder = os.open(path.parent, os.O_RDONLY | os.O_DIRECTORY | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise _write_error(path, e) from None
    try:
        _write_then_rename(path, tmp, data, sync, folder)
    finally:
        os.close(folder)


_DIR_FD = {os.open, os.rename, os.unlink} <= os.supports_dir_fd  # POSIX: rename replaces the destination


def _write_then_rename(path: Path, tmp: Path, data: bytes | str | Callable[[BinaryIO], None], sync: bool,
                       folder: int | None) -> None:
    name, target = (tmp.name, path.name) if folder is not None else (str(tmp), str(path))
    try:
        fd = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666, dir_fd=folder)
        with os.fdopen(fd, "wb") as f:
            if callable(data):
                data(f)
            else:
                f.write(data.encode("utf-8") if isinstance(data, str) else data)
            f.flush()
            if sync:
                os.fsync(f.fileno())
        if (why := _not_ours(os.fspath(path))) is not None:  # made meanwhile: still not ours to replace
            raise WriteError(f"cannot write {path}: it {why}")
        if folder is not None:
            os.rename(name, target, src_dir_fd=folder, dst_dir_fd=folder)
        else:
            os.replace(name, target)
    except BaseException as e:
        try:
            os.unlink(name, dir_fd=folder)
        except OSError:
            pass
        if isinstance(e, OSError) and not isinstance(e, AbsprobError):
            raise _write_error(path, e) from None
        raise


FULL_DISK = (errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC))


def _write_error(path: Path, e: OSError) -> WriteError:
    if e.errno in FULL_DISK:
        return WriteError(f"disk full while writing {path}")
    return WriteError(f"cannot write {path}: {e.strerror or e}")


def make_folder(path: str | os.PathLike, error: ErrorKind = FileFormatError, what: str = "folder") -> Path:
    """``path`` and its missing parents as folders; a file (or anything but a folder) standing
    where one of them belongs is named, and so is a full disk."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        blocker = next((p for p in reversed((path, *path.parents)) if os.path.lexists(p) and not p.is_dir()), None)
        if blocker is not None:
            raise error(f"cannot use {what} {path}: {blocker} is a file, not a folder (move it away)", str(blocker)) from None
        raise error(f"cannot create {what} {path}: {e.strerror or e}", str(path)) from None
    if not path.is_dir():  # created, then replaced at once by someone else
        raise error(f"cannot use {what} {path}: it is not a folder", str(path))
    return path


def folder_identity(path: str | os.PathLike) -> tuple[int, int] | None:
    """(device, inode) of the folder at ``path``, or None when there is no folder there: the
    same folder keeps it when written to, a deleted, renamed or replaced one does not."""
    try:
        info = os.stat(path)
    except OSError:
        return None
    return (info.st_dev, info.st_ino) if stat.S_ISDIR(info.st_mode) else None


def remove_temporaries(root: str | os.PathLike, depth: int = 2) -> int:
    """Remove the temporaries :func:`atomic_write` left under ``root`` (at most ``depth``
    folders down) when a writer was killed. Only names of the form ``.NAME.PID.THREAD.tmp``
    whose process PID is gone are touched, so a folder shared with a running writer is safe.
    Returns how many there were."""
    removed, folders = 0, [(Path(root), 0)]
    while folders:
        folder, level = folders.pop()
        try:
            entries = list(os.scandir(folder))
        except OSError:
            continue
        for entry in entries:
            if entry.is_dir(follow_symlinks=False) and level < depth:
                folders.append((Path(entry.path), level + 1))
            elif (m := _TEMPORARY.fullmatch(entry.name)) and entry.is_file(follow_symlinks=False) \
                    and not process_alive(int(m.group(1))):
                try:
                    os.remove(entry.path)
                    removed += 1
                except OSError:
                    pass
    return removed


def process_alive(pid: int) -> bool:
    """Whether process ``pid`` may still run: False only when the system says it is gone."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # someone else's live process, or a pid we cannot ask about: leave its file
    return True


_TEMPORARY = re.compile(r"\..+\.([0-9]+)\.[0-9]+" + re.escape(TEMPORARY_SUFFIX))


def save_figure(figure: Any, path: str | os.PathLike, **options: Any) -> None:
    """A matplotlib figure written atomically, in the format its suffix names."""
    fmt = os.path.splitext(os.fspath(path))[1][1:].lower() or "png"
    atomic_write(path, lambda f: figure.savefig(f, format=fmt, **options))


def check_picture_format(path: str | os.PathLike, option: str) -> None:
    """Before the work: the suffix of ``path`` names a format matplotlib can write."""
    from matplotlib.backend_bases import FigureCanvasBase  # start-up: checked before the work, drawn after it

    fmt = os.path.splitext(os.fspath(path))[1][1:].lower()
    known = FigureCanvasBase.get_supported_filetypes()
    if fmt not in known:
        raise ParameterError(f"{option} {os.fspath(path)}: unknown picture format {fmt!r} "
                             f"(known: {', '.join(sorted(known))})")
