"""The one switch between compiled and plain-Python physics: numba when it is there.

Every compiled function of the physics is written once, in the subset of Python numba
compiles (scalars, numpy arrays, loops; no Python objects), and decorated with :func:`njit`:

* numba installed and enabled: compiled on first call (``nogil``), the machine code cached on
  disk (numba's ``cache=True``: next to the source when that directory is writable, else in the
  user's cache directory, ``~/.cache/numba``; where neither is writable -- a read-only install
  space and no home -- it compiles in memory at every start and :data:`CACHE` says so), stamped
  with the digest of every physics source (:func:`sources_stamp`), so that an edit of any of
  them, not only of the function's own file, recompiles;
* numba absent, or ``NUMBA_DISABLE_JIT=1``: the very same functions run as plain Python.

So there is one implementation, and the test suite runs it both ways.  :func:`warm_up` compiles
(or loads from the cache) everything registered with :func:`on_warm_up` ahead of the first use
(the node calls it at start-up, before it declares itself ready) and says how long it took.
"""

from __future__ import annotations

import functools
import hashlib
import os
import time
from collections.abc import Callable, Collection
from typing import Any, TypeVar, cast

F = TypeVar('F', bound=Callable[..., Any])

numba: Any
try:  # pragma: no branch - one of the two
    import numba
    NUMBA_VERSION: str | None = str(numba.__version__)
except ImportError:  # pragma: no cover - numba is a dependency; its absence is the fallback
    numba = None
    NUMBA_VERSION = None

#: The directory whose sources the compiled functions come from (every ``njit`` is in physics/).
SOURCES_DIR = os.path.dirname(os.path.abspath(__file__))


def sources_stamp(directory: str = SOURCES_DIR) -> bytes:
    """A digest of every ``*.py`` of ``directory`` (names and contents): the stamp each cached
    compiled function of the physics is stored with.

    numba stamps a cached function with its own source file only, while the machine code it caches
    also holds every compiled function it calls, inlined or linked, from the other files: after an
    edit of ``forces.py`` a cached kernel of ``kernel.py`` would run the old force laws.  Stamped
    with the whole directory, any edit of any physics source invalidates every cached function.
    """
    h = hashlib.sha256()
    for name in sorted(os.listdir(directory)):
        if name.endswith('.py'):
            path = os.path.join(directory, name)
            st = os.stat(path)
            h.update(name.encode())
            h.update(_file_digest(path, st.st_mtime_ns, st.st_size))
    return h.digest()


@functools.lru_cache(maxsize=256)
def _file_digest(path: str, mtime_ns: int, size: int) -> bytes:  # the stat is the memo's key
    with open(path, 'rb') as f:
        return hashlib.sha256(f.read()).digest()


def _install_package_stamp() -> str:
    """Put locators first in numba's list that stamp the physics' cached functions with
    :func:`sources_stamp` (numba's own locators, in their order, for where the cache lives).

    Returns 'package' when installed, else 'per-file' (a numba whose caching internals differ:
    its own per-file stamp applies, and :func:`status` says so)."""
    try:
        from numba.core import caching
        impl = getattr(caching, 'CacheImpl', None) or caching._CacheImpl  # type: ignore[attr-defined]  # older numba
        bases = [getattr(caching, n, None) or getattr(caching, '_' + n)
                 for n in ('UserProvidedCacheLocator', 'InTreeCacheLocator', 'UserWideCacheLocator')]
        classes = impl._locator_classes
    except (ImportError, AttributeError):  # pragma: no cover - numba's internals moved
        return 'per-file'

    def stamped(base: Any) -> Any:
        class Stamped(base):  # type: ignore[misc, valid-type]
            @classmethod
            def from_function(cls, py_func: Any, py_file: str) -> Any:
                if os.path.dirname(os.path.abspath(py_file)) != SOURCES_DIR:
                    return None  # someone else's function: numba's own locators
                return super().from_function(py_func, py_file)

            def get_source_stamp(self) -> Any:
                return sources_stamp()

        Stamped.__name__ = Stamped.__qualname__ = 'PhysicsStamped' + base.__name__.lstrip('_')
        return Stamped

    if not any(getattr(c, '__name__', '').startswith('PhysicsStamped') for c in classes):
        classes[0:0] = [stamped(b) for b in bases]
    return 'package'

#: True when :func:`njit` really compiles (numba there, ``NUMBA_DISABLE_JIT`` unset or 0).
ENABLED: bool = numba is not None and os.environ.get('NUMBA_DISABLE_JIT', '0').strip() in ('', '0')
#: 'disk' while every compiled function so far could cache on disk, 'memory' once one could not.
CACHE: str = 'disk' if ENABLED else 'none'
#: How a cached function is invalidated: 'package' (any edit of a physics source, see
#: :func:`sources_stamp`), 'per-file' (numba's own stamp), 'none' (not compiled).
CACHE_STAMP: str = _install_package_stamp() if ENABLED else 'none'

_warm_ups: list[tuple[str, Callable[[], object]]] = []


def _compile(fn: F, **options: object) -> F:
    global CACHE
    if not ENABLED:
        return fn
    try:
        return cast(F, numba.njit(cache=True, nogil=True, **options)(fn))
    except RuntimeError:  # "cannot cache function ...: no locator available" (nowhere writable)
        CACHE = 'memory'
        return cast(F, numba.njit(cache=False, nogil=True, **options)(fn))


def njit(fn: F) -> F:
    """Compile ``fn`` with numba (nopython, nogil, cached on disk), or return it unchanged."""
    return _compile(fn)


def njit_inline(fn: F) -> F:
    """:func:`njit`, and inlined into its compiled caller (numba's ``inline='always'``).

    For the functions that take a function (an rhs, a guard): numba passes a compiled function
    from one compiled function to another as the address of its Python object, and a caller
    holding such an address cannot be cached on disk (it would recompile for seconds at every
    start).  Inlined, the callee stays a direct call and the caller (the kernel's loop, a test's
    driver) caches.  Called from Python with a function argument, these compile per process:
    call them from a compiled function that names its function argument as a global instead.
    """
    return _compile(fn, inline='always')


def plain(fn: F) -> F:
    """The plain-Python function behind a compiled one (itself when not compiled): for a caller
    that must pass Python callables (a Python support motion's guards) to a self-contained
    compiled routine, e.g. the crossing locator."""
    return getattr(fn, 'py_func', fn)  # type: ignore[no-any-return]


def entry_point(fn: Any, example: tuple[Any, ...]) -> Any:
    """The machine code of the compiled ``fn`` for the argument types of ``example``, called
    without numba's type dispatch (its CPython wrapper, from ``Dispatcher.compile`` of their
    signature: compiled or loaded from the disk cache as a call would); ``fn`` itself when it is
    not compiled (numba absent or disabled).  It saves the dispatcher's typing of every argument
    at every call (about 0.1 us an array).  The caller must pass exactly these types every time:
    nothing checks them (an array of another dtype, layout or writability is read as if it were
    of this one) -- arrays the caller made itself, or checked once.  Called with another number
    of arguments it raises TypeError, like any function."""
    compile_sig = getattr(fn, 'compile', None)
    if not ENABLED or compile_sig is None:
        return fn
    return compile_sig(tuple(numba.typeof(a) for a in example))


def on_warm_up(name: str, fn: Callable[[], object]) -> None:
    """Register ``fn`` (no arguments) to run at :func:`warm_up`: it calls the compiled
    functions of one module once on a small problem, so they compile (or load) ahead."""
    _warm_ups.append((name, fn))


def warm_up(skip: Collection[str] = ()) -> dict[str, float]:
    """Compile or load every registered module ahead of use (but those named in ``skip``: warmed
    already); the seconds each took."""
    out: dict[str, float] = {}
    for name, fn in list(_warm_ups):
        if name in skip:
            continue
        t0 = time.perf_counter()
        fn()
        out[name] = time.perf_counter() - t0
    return out


def status() -> dict[str, object]:
    """What the physics runs on: numba's version, whether it compiles, where it caches."""
    return {'numba': NUMBA_VERSION, 'compiled': ENABLED, 'cache': CACHE, 'cache_stamp': CACHE_STAMP}
