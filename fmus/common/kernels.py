"""Compiled kernels from the same Python source: numba's ``njit`` when numba is installed and
enabled, else the plain Python function.

One equation set serves the FMUs, the monolithic reference and the linearisation
(``docs/architecture.md``): the hot functions of the models are written once, in the subset of
Python and numpy that numba compiles, and decorated with :func:`kernel`.  With numba absent,
or ``RAILCOSIM_NUMBA=0`` in the environment, the very same functions run interpreted.

The compile cache (``docs/kernels.md``).  numba's own cache (``njit(cache=True)``) keeps its
files beside the source (``__pycache__``) or in a folder named after the source's path, so
it misses in every FMU: each instance is extracted into a fresh temporary folder, and the
bundled model package has a unique module name per FMU (``master/build.py``).  A kernel's
cache here is keyed by *content* instead:

* the *source tree* of a kernel is the folder that holds ``common/kernels.py`` (the FMU's
  bundled package ``rcs_<fmu>_<hash>/``, or ``railcosim.fmus`` when installed) for a kernel
  defined below it, else the kernel's own file.  Its stamp is the SHA-256 of the tree's
  files (relative paths and bytes; ``__pycache__`` and the generated top ``__init__.py``
  left out), computed once per process.  The whole tree, not the one file, because a
  compiled kernel has every kernel it calls compiled into it: a change of a callee in
  another file must miss too;
* its files live in ``<cache>/numba/<stamp[:24]>/<folder in the tree>/`` with
  ``<cache>`` = ``$RAILCOSIM_CACHE_DIR``, else ``$XDG_CACHE_HOME/railcosim``, else
  ``~/.cache/railcosim``; so every copy of the same sources, wherever extracted and under
  whatever package name, finds the same compiled code;
* the compiled code refers to its module by name (numba's environment of a function is
  rebuilt by importing it; a kernel passed to a kernel is part of the signature): the
  cache records the module and package names it was compiled under, maps them to the
  loading kernel's on load, and pickles kernels by module and name, not by value;
* it never breaks a model: an unwritable cache folder falls back to numba's own cache (and
  to none), a corrupt or foreign index or data file to compiling (and rewriting it).

numba's index keys (signature, CPU, bytecode) and version check are kept as they are.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import io
import os
import pickle
from pathlib import Path

#: False with ``RAILCOSIM_NUMBA=0`` (or off/false/no) in the environment: numba not even imported.
ENABLED = os.environ.get("RAILCOSIM_NUMBA", "1").strip().lower() not in ("0", "off", "false", "no")

numba = None
if ENABLED:
    try:  # numba is optional: without it (or broken) every kernel runs interpreted
        import numba
    except Exception:  # pragma: no cover - exercised where numba is not installed
        numba = None

#: False where the kernels run interpreted (numba missing, or RAILCOSIM_NUMBA=0/off/false/no).
COMPILED = numba is not None

#: Every compiled kernel made in this process (numba dispatchers), for :func:`cache_stats`.
KERNELS: list = []

#: The source tree of the kernels below it: the folder holding ``common/kernels.py``.
TREE = Path(__file__).resolve().parent.parent

#: Version of this cache's data-file layout (part of every data file).
_LAYOUT = "railcosim-kernel-cache-2"


def kernel(function=None, **options):
    """Decorate a numba-compatible function: compiled (``numba.njit(**options)`` with the
    content-keyed compile cache of this module, unless ``cache=False``) when
    :data:`COMPILED`, else returned unchanged.  Usable bare (``@kernel``) or with options
    (``@kernel(inline="always")``)."""
    def wrap(fn):
        if not COMPILED:
            return fn
        opts = dict(options)
        cache = opts.pop("cache", True)
        dispatcher = numba.njit(**opts)(fn)
        if cache and hasattr(dispatcher, "enable_caching"):
            dispatcher._railcosim_kernel = True
            _attach_cache(dispatcher)
            KERNELS.append(dispatcher)
        return dispatcher
    return wrap if function is None else wrap(function)


def cache_dir() -> Path:
    """Folder of the compiled kernels: ``$RAILCOSIM_CACHE_DIR/numba``, else
    ``$XDG_CACHE_HOME/railcosim/numba``, else ``~/.cache/railcosim/numba``."""
    root = os.environ.get("RAILCOSIM_CACHE_DIR")
    if not root:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"),
                                                                 ".cache")
        root = os.path.join(base, "railcosim")
    return Path(root) / "numba"


def cache_stats() -> dict[str, int]:
    """Over every kernel of this process: ``kernels`` made, signatures ``loaded`` from the
    cache and ``compiled`` (cache misses; each compile is saved for the next process)."""
    hits = sum(sum(k.stats.cache_hits.values()) for k in KERNELS)
    misses = sum(sum(k.stats.cache_misses.values()) for k in KERNELS)
    return {"kernels": len(KERNELS), "loaded": hits, "compiled": misses}


def digest_files(files) -> str:
    """SHA-256 (hex) of a source tree given as (relative POSIX path, bytes) pairs: paths and
    contents in the order of the paths; ``__pycache__`` folders, compiled files and the top
    ``__init__.py`` (which the build generates per FMU, and which holds no kernel) left out.
    The stamp of every kernel of that tree (``master/build.py`` computes it from an FMU's
    zip to find its warm-up)."""
    h = hashlib.sha256()
    for rel, data in sorted(files):
        parts = rel.split("/")
        if "__pycache__" in parts or rel.endswith((".pyc", ".pyo")) or rel == "__init__.py":
            continue
        h.update(f"{rel}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()


@functools.lru_cache(maxsize=None)
def tree_digest(tree: str) -> str:
    """:func:`digest_files` of the files below folder ``tree``; once per process."""
    root = Path(tree)
    return digest_files((p.relative_to(root).as_posix(), p.read_bytes())
                        for p in root.rglob("*")
                        if p.is_file() and "__pycache__" not in p.relative_to(root).parts)


@functools.lru_cache(maxsize=None)
def file_digest(path: str) -> str:
    """SHA-256 (hex) of one file's contents (a kernel outside the source tree)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@functools.lru_cache(maxsize=None)
def _used(folder: str) -> None:
    """Mark a stamp folder of the cache as used now (its mtime, once per process), so that
    :func:`prune_cache` keeps it."""
    try:
        os.makedirs(folder, exist_ok=True)
        os.utime(folder)
    except OSError:
        pass


def prune_cache(max_age_days: float = 14.0) -> int:
    """Delete the stamp folders of the cache not used for ``max_age_days`` days (sources
    edited or rebuilt since; every change of a source tree makes a new folder).  Returns how
    many were deleted; never raises."""
    import shutil
    import time

    limit, removed = time.time() - max_age_days * 86400.0, 0
    try:
        folders = [p for p in cache_dir().iterdir() if p.is_dir()]
    except OSError:
        return 0
    for folder in folders:
        try:
            if folder.stat().st_mtime < limit:
                shutil.rmtree(folder)
                removed += 1
        except OSError:
            pass
    return removed


def _source_key(py_file: str, module: str) -> tuple[str, Path, str | None]:
    """(stamp, cache folder, package prefix of ``module``) of a kernel defined in
    ``py_file`` as module ``module``."""
    path = Path(py_file).resolve()
    try:
        rel = path.relative_to(TREE)
    except ValueError:
        stamp = file_digest(str(path))
        return stamp, cache_dir() / f"{path.stem}-{stamp[:24]}", None
    stamp = tree_digest(str(TREE))
    _used(str(cache_dir() / stamp[:24]))
    folder = cache_dir() / stamp[:24] / "-".join(rel.parent.parts or ("_",))
    inner = ".".join(rel.with_suffix("").parts)
    if rel.name == "__init__.py":
        inner = ".".join(rel.parent.parts)
    prefix = None
    if inner and module.endswith("." + inner):
        prefix = module[: -len(inner) - 1]
    return stamp, folder, prefix


def _renamer(saved_module: str, saved_prefix: str | None, module: str,
             prefix: str | None):
    """Map a module name recorded at compile time to this process's name of it."""
    def rename(name):
        if name == saved_module:
            return module
        if saved_prefix and prefix and name is not None \
                and name.startswith(saved_prefix + "."):
            return prefix + name[len(saved_prefix):]
        return name
    return rename


if COMPILED:
    from numba.core import caching as _caching
    from numba.core import environment as _environment
    from numba.core import serialize as _serialize
    from numba.core.dispatcher import Dispatcher as _Dispatcher

    class _TreeLocator(_caching._CacheLocator):
        """numba cache locator keyed by the content of the kernel's source tree."""

        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            self._module = py_func.__module__
            self._stamp, self._path, self._prefix = _source_key(py_file, self._module)

        def get_cache_path(self):
            return str(self._path)

        def get_source_stamp(self):
            return self._stamp

        def get_disambiguator(self):
            return str(self._lineno)

        @classmethod
        def from_function(cls, py_func, py_file):
            if not os.path.isfile(py_file):
                return None
            try:
                self = cls(py_func, py_file)
                self.ensure_cache_path()
            except OSError:
                return None
            return self

    class _TreeCacheImpl(_caching.CompileResultCacheImpl):
        _locator_classes = [_TreeLocator]

    _KIND = "railcosim-kernel"

    class _Pickler(_serialize.NumbaPickler):
        """numba's pickler; a kernel (a dispatcher made by :func:`kernel`, e.g. the type of
        a kernel passed to a kernel) by its module and name, not by value."""

        def persistent_id(self, obj):
            if isinstance(obj, _Dispatcher) and getattr(obj, "_railcosim_kernel", False):
                return (_KIND, obj.py_func.__module__, obj.py_func.__qualname__)
            return None

    class _Unpickler(pickle.Unpickler):
        """Rebuilds numba's function environments, and finds the kernels, under this
        process's module names (``rename``)."""

        def __init__(self, data, rename):
            super().__init__(io.BytesIO(data))
            self._rename = rename

        def find_class(self, module, name):
            if module == "numba.core.environment" and name == "_rebuild_env":
                rename = self._rename

                def rebuild_env(modname, consts, env_name):
                    return _environment._rebuild_env(rename(modname), consts, env_name)
                return rebuild_env
            return super().find_class(module, name)

        def persistent_load(self, pid):
            kind, module, qualname = pid
            if kind != _KIND:
                raise pickle.UnpicklingError(f"unknown persistent id {pid!r}")
            obj = importlib.import_module(self._rename(module))
            for part in qualname.split("."):
                obj = getattr(obj, part)
            if not isinstance(obj, _Dispatcher):
                raise pickle.UnpicklingError(f"{module}.{qualname} is no kernel here")
            return obj

    class _IndexFile(_caching.IndexDataCacheFile):
        """numba's index and data files, robust and independent of module names: each
        holds the module and package names it was written under beside numba's pickle
        (made by :class:`_Pickler`, read by :class:`_Unpickler` with those names mapped
        to this process's)."""

        def __init__(self, cache_path, filename_base, source_stamp, locator):
            super().__init__(cache_path, filename_base, source_stamp)
            self._module_name = locator._module
            self._prefix = locator._prefix

        def _dump(self, obj):
            with io.BytesIO() as buf:
                _Pickler(buf, protocol=4).dump(obj)
                inner = buf.getvalue()
            return pickle.dumps((_LAYOUT, self._module_name, self._prefix, inner), protocol=4)

        def _undump(self, data):
            layout, saved_module, saved_prefix, inner = pickle.loads(data)
            if layout != _LAYOUT:
                raise ValueError(f"cache file layout {layout!r}, expected {_LAYOUT!r}")
            rename = _renamer(saved_module, saved_prefix, self._module_name, self._prefix)
            return _Unpickler(inner, rename).load(), rename

        def _load_index(self):
            try:
                with open(self._index_path, "rb") as f:
                    version = pickle.load(f)
                    data = f.read()
                if version != self._version:
                    return {}
                (stamp, overloads), _ = self._undump(data)
            except Exception:      # missing, corrupt or foreign: compile, rewrite on save
                return {}
            return overloads if stamp == self._source_stamp else {}

        def save(self, key, data):
            # the key goes into the data file too: two processes saving two signatures of
            # one kernel at once can leave the index pointing at the other's data file
            super().save(key, (key, data))

        def load(self, key):
            found = super().load(key)
            if found is None or found[0] != key:
                return None
            return found[1]

        def _load_data(self, name):
            with open(self._data_path(name), "rb") as f:
                (key, data), rename = self._undump(f.read())
            fndesc = data[1]
            if getattr(fndesc, "modname", None) is not None:
                fndesc.modname = rename(fndesc.modname)
            return key, data

    class _TreeCache(_caching.FunctionCache):
        """numba's per-function cache with the content-keyed locator; never raises."""

        _impl_class = _TreeCacheImpl

        def __init__(self, py_func):
            super().__init__(py_func)
            locator = self._impl.locator
            self._cache_file = _IndexFile(self._cache_path, self._impl.filename_base,
                                          locator.get_source_stamp(), locator)

        def load_overload(self, sig, target_context):
            try:
                return super().load_overload(sig, target_context)
            except Exception:      # unreadable or stale entry: compile instead
                return None

        def save_overload(self, sig, data):
            try:
                super().save_overload(sig, data)
            except Exception:      # unwritable: the next process compiles again
                pass


def _attach_cache(dispatcher) -> None:
    """Give ``dispatcher`` the content-keyed cache; numba's own where that cannot be made
    (no writable cache folder, a numba without these internals), else none."""
    try:
        dispatcher._cache = _TreeCache(dispatcher.py_func)
        return
    except Exception:
        pass
    try:
        dispatcher.enable_caching()
    except Exception:
        pass
