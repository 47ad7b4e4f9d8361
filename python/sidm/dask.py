"""LOD chains of a directory of meshes on a Dask cluster (issue 21).

    python -m sidm.dask DIR OUT --budgets 0.02,0.05 [--format glb] [--scheduler ADDRESS]

::

    files := the mesh files of DIR, sorted by name (as `sidm lod DIR` lists them),
             checked before any work (options, no output naming an input)
    client := Client(ADDRESS)  or  LocalCluster(one worker process per core, 1 thread each)
    one task per file: sidm.lod(file, budgets, OUT)   (on a worker; Rust writes every output
                                                        atomically; the worker's rayon pool
                                                        is its own thread count)
    merged := {"files": [summaries in file order], "failed": [{"file", "error"}], "total_ms"}
    print merged (the shape of `sidm lod --json`); exit 1 if a file failed

A file that fails (bad mesh, a worker lost) is reported in ``failed`` while the others
finish; each task writes the same files ``sidm lod`` writes for that file. OUT must be
reachable by every worker at the same path (a shared file system on a real cluster).

An existing cluster is given by its scheduler address, e.g. from dask-jobqueue
(``SLURMCluster(...).scheduler_address``), a Kubernetes ``KubeCluster`` or Coiled
(``coiled.Cluster(...).scheduler_address``); its workers need ``pip install sidm`` and
``dask[distributed]``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from typing import Any, Dict, List, Optional, Sequence

import sidm
from sidm import _sidm

__all__ = ["lod_batch", "main"]


def _threads_here() -> None:
    """Size this worker's thread pool to the worker's own thread count (once per process)."""
    try:
        from distributed import get_worker

        _sidm.set_threads(get_worker().state.nthreads)
    except (ImportError, ValueError, AttributeError):
        pass


def _lod_one(path: str, budgets: List[float], out_dir: str, format: str, options: Dict[str, Any]) -> Dict[str, Any]:
    """One task: the chain of one file; its summary, or its one-line error."""
    _threads_here()
    try:
        return {"summary": sidm.lod(path, budgets, out_dir, format, **options)["files"][0]}
    except sidm.SidmError as e:
        return {"error": str(e)}


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def lod_batch(
    directory: str,
    out_dir: str,
    budgets: Sequence[float],
    *,
    format: str = "glb",
    scheduler: Optional[str] = None,
    workers: Optional[int] = None,
    **options: Any,
) -> Dict[str, Any]:
    """The LOD chains of every mesh file of ``directory`` on a Dask cluster.

    ``scheduler``: the address of an existing cluster; None starts a LocalCluster with
    ``workers`` worker processes (default: one per core) of one thread each. ``options``
    are :func:`sidm.lod`'s keywords. Returns ``{"files", "failed", "total_ms"}`` as
    ``sidm lod --json`` prints it. Raises :class:`sidm.SidmError` before any work for bad
    options, a directory without mesh files, or an output that would replace an input.
    """
    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    budgets = [float(b) for b in budgets]
    loop = sidm._loop(
        options.pop("target_faces", None),
        options.pop("ratio", None),
        options.pop("batch", 0.05),
        options.pop("patience", 1),
        options.pop("resolution", None),
        options.pop("estimates", "on"),
        options.pop("curvature", "taubin"),
        options.pop("bins", None),
    )
    decimation = sidm._decimation(
        options.pop("preserve_boundary", False),
        options.pop("attribute_weight", 0.001),
        options.pop("source_flip_guard", True),
    )
    loop["max_error"] = float(options.pop("max_error", 0.01))
    if options:
        raise sidm.SidmError(f"unknown options: {', '.join(sorted(options))}")
    files = [os.fspath(p) for p in _sidm.LodBatch([directory], budgets, out_dir, format, loop, decimation).inputs]
    task_options = {**loop, **decimation}
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers or _cores(), threads_per_worker=1, processes=True)
        client = Client(cluster)
    else:
        cluster, client = None, Client(scheduler)
    try:
        futures = client.map(_lod_one, files, budgets=budgets, out_dir=out_dir, format=format,
                             options=task_options, pure=False)
        outcomes = []
        for f in futures:
            try:
                outcomes.append(f.result())
            except Exception as e:  # a lost worker, a task that could not run
                outcomes.append({"error": f"{type(e).__name__}: {e}"})
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    done = [o["summary"] for o in outcomes if "summary" in o]
    failed = [{"file": p, "error": o["error"]} for p, o in zip(files, outcomes) if "error" in o]
    return {"files": done, "failed": failed, "total_ms": (time.perf_counter() - t0) * 1e3}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m sidm.dask",
        description="LOD chains by SIDM budgets of every mesh file of DIR, one Dask task per file; "
        "prints one JSON object shaped like `sidm lod --json`.",
    )
    p.add_argument("dir", metavar="DIR", help="directory of .obj/.ply/.gltf/.glb/.stl files (not recursive)")
    p.add_argument("out", metavar="OUT", help="output directory (created if missing), reachable by every worker")
    p.add_argument("--budgets", required=True, metavar="B1,B2,...", help="SIDM budgets, one level each")
    p.add_argument("--format", default="glb", choices=["obj", "gltf", "glb"], help="output format (default glb)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing cluster's scheduler (default: a LocalCluster)")
    p.add_argument("--workers", type=int, metavar="N", help="LocalCluster worker processes (default: one per core)")
    p.add_argument("--faces", type=int, metavar="N", help="floor: never below N faces")
    p.add_argument("--ratio", type=float, metavar="R", help="floor: never below this fraction (default 0.01)")
    p.add_argument("--batch", type=float, default=0.05, metavar="F", help="checkpoint every F of the faces")
    p.add_argument("--patience", type=int, default=1, metavar="K", help="checkpoints past the first failure")
    p.add_argument("--max-error", type=float, default=0.01, metavar="E", help="Hausdorff bound of every level (1 = off)")
    p.add_argument("--estimates", default="on", choices=["on", "off", "audit"])
    p.add_argument("--curvature", default="taubin", choices=["taubin", "cotan"])
    p.add_argument("--bins", type=int, metavar="N", help="entropy bin count")
    p.add_argument("--preserve-boundary", action="store_true")
    p.add_argument("--attribute-weight", type=float, default=0.001, metavar="W")
    p.add_argument("--no-source-flip-guard", action="store_true")
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The command line; returns the exit code (0, 1 if a file failed, 2 on bad usage)."""
    a = _parser().parse_args(argv)
    try:
        budgets = [float(b) for b in a.budgets.split(",")]
        merged = lod_batch(
            a.dir, a.out, budgets, format=a.format, scheduler=a.scheduler, workers=a.workers,
            target_faces=a.faces, ratio=a.ratio, batch=a.batch, patience=a.patience,
            max_error=a.max_error, estimates=a.estimates, curvature=a.curvature, bins=a.bins, preserve_boundary=a.preserve_boundary,
            attribute_weight=a.attribute_weight, source_flip_guard=not a.no_source_flip_guard,
        )
    except (sidm.SidmError, ValueError) as e:
        print(f"sidm: error: {e}", file=sys.stderr)
        return 2
    for f in merged["failed"]:
        print(f"sidm: error: {f['error']}", file=sys.stderr)
    print(json.dumps(merged, indent=2))
    return 1 if merged["failed"] else 0


if __name__ == "__main__":
    # Run the importable module's main, so the tasks pickle as sidm.dask._lod_one (by
    # reference) rather than as functions of __main__.
    from sidm.dask import main as _main

    sys.exit(_main())
