"""``python -m youbot_core.warm``: load the compiled servo kernel into numba's cache before the first run.

``make setup`` runs it, so the first demo and every test process load the kernel warm instead of
compiling it (B1 in ``make bench`` measures both: 0.9 s warm and 21 s cold per process on 2
cores). Where the cache lives: ``NUMBA_CACHE_DIR`` if set, else ``__pycache__`` beside
``youbot_core/kernel.py`` (numba falls back to ``~/.cache/numba`` when that is not writable); run
this as the user who runs the nodes.
"""

from __future__ import annotations

from youbot_core import servo


def main(argv: list[str] | None = None) -> int:
    """Load (and if need be compile) the kernel now; one line says how.

    ``make setup`` runs it, so the first demo and every test process load the kernel warm.
    """
    import sys
    import time

    t0 = time.perf_counter()
    chosen = servo.backend()
    took = time.perf_counter() - t0
    if not isinstance(chosen, servo.CompiledBackend):
        print(f"youbot_core.warm: numpy reference ({chosen.reason or f'{servo.KERNEL_ENV}=numpy'})", file=sys.stderr)
        return 0
    report = chosen.kernel.cache_report()
    compiled = sum(report["cache_misses"].values())
    how = f"compiled {compiled} entry points" if compiled else "loaded from the cache"
    print(
        f"youbot_core.warm: compiled kernel ready in {took:.1f} s ({how}; numba {report['numba']}, "
        f"cache {report['cache_dir']})"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
