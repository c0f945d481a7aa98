"""Loading jitted functions from numba's cache at the cost of loading them.

A warm ``dualsteer simulate`` loads its jitted functions (the generated
model's residual, iteration matrix and outputs, the input-profile kernel) from
numba's cache.  Before it loads the first one, numba's ``load_overload``
refreshes its CPU target context: it imports and installs every lowering and
typing registry (numba.np.arraymath, which imports scipy.linalg, the typed
containers, the random generators, ...), 0.45-0.65 s that compiling needs but
running cached machine code does not.  :func:`load_or_compile` loads functions
whose cache entries exist (:func:`is_cached`: numba's own index look-up for
the signature, this machine and the current source) with that refresh
deferred (:func:`registries_deferred`), and compiles the others as numba
always does.

Why deferring is safe: rebuilding a cached function links its object code
(numba's codegen, set up when numba's target context is made) and runs its
``reload_init``; the code calls numba's runtime (NRT), which is initialised
here just as the refresh would.  Calling a dispatcher whose signatures are
fixed (``disable_compile``) with matching arguments dispatches on the argument
types in C, without typing.  Any compilation later on refreshes as usual
(numba's compiler refreshes both contexts before it compiles).  Nothing is
compiled inside the deferred section: should a cache entry that the index
lists fail to load there, that function is compiled after the section, the
ordinary way.  The private names used (``Dispatcher._cache`` and
``_compiler``, ``_CacheImpl._index_key``, ``IndexDataCacheFile._load_index``)
are those of numba 0.61-0.68 (pyproject.toml's range); with another numba
that lacks them, :func:`is_cached` says False and everything takes numba's
ordinary path.
"""
from __future__ import annotations

from contextlib import contextmanager


def is_cached(function, signature) -> bool:
    """Whether a jitted ``function`` (``cache=True``) is compiled, or numba's cache
    index lists compiled code of it for ``signature`` on this machine and for its
    current source; reads the index file, loads nothing."""
    if function.signatures:
        return True
    try:
        cache = function._cache
        key = cache._index_key(signature, function.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except (AttributeError, TypeError):     # another numba, or not a caching dispatcher
        return False


@contextmanager
def registries_deferred():
    """numba's CPU target context without its registry refresh in this block
    (see the module docstring); under numba's compiler lock, so that no other
    thread compiles meanwhile."""
    from numba.core.compiler_lock import global_compiler_lock
    from numba.core.registry import cpu_target
    from numba.core.runtime import rtsys

    context = cpu_target.target_context
    with global_compiler_lock:
        context.refresh = lambda: rtsys.initialize(context)
        try:
            yield
        finally:
            del context.refresh


class _NotLoaded(Exception):
    """A function that was to be loaded from the cache would have been compiled."""


@contextmanager
def _loading_only(function):
    """``function.compile`` loads from the cache or raises :class:`_NotLoaded`, and
    never compiles: a compilation without the refresh would fail, and numba keeps a
    failed compilation of a signature and raises it again at every later attempt."""
    compiler = function._compiler

    def refuse(*args, **kwargs):
        raise _NotLoaded

    compiler.compile = refuse
    try:
        yield
    finally:
        del compiler.compile


def load_or_compile(pairs, compile_rest=None) -> None:
    """Compile each ``(function, signature)`` of ``pairs`` and disable further
    compilation of it: those numba's cache holds are loaded first with the
    registry refresh deferred; ``compile_rest(indices)`` (default: nothing) is
    given the indices of the pairs that are then still not compiled, before
    this compiles (or loads) each of those in turn the ordinary way."""
    pairs = list(pairs)
    if all(f.signatures for f, _ in pairs):
        return          # all compiled or loaded already (every Model.numba() after the first: reads no index file)
    cached = [k for k, (f, s) in enumerate(pairs) if is_cached(f, s)]
    if cached:
        try:
            with registries_deferred():
                for k in cached:
                    try:
                        with _loading_only(pairs[k][0]):
                            _compile(*pairs[k])
                    except _NotLoaded:      # its entry did not load: compiled the ordinary way below
                        pass
        except AttributeError:              # another numba's dispatcher: the ordinary way below
            pass
    rest = [k for k, (f, s) in enumerate(pairs) if not f.signatures]
    if rest and compile_rest is not None:
        compile_rest(rest)
    for k in rest:
        _compile(*pairs[k])


def _compile(function, signature) -> None:
    if not function.signatures:
        function.compile(signature)
        function.disable_compile()
