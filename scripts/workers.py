"""Independent tasks of a study (a sweep and its figure, one replay's figure) on a few forked worker processes.

Figures are matplotlib drawing, one core each: on the 2-core machine two workers halve a study's wall time.
The workers are forked from the study's process, so they start with its imports (matplotlib, numpy, the
Python module) already loaded; results come back in the order of the tasks, whatever order they finish in.
"""
import multiprocessing
import os


def default_jobs():
    """Two workers (the machine is shared), fewer on a single core; SCREWPROP_PLOT_JOBS overrides."""
    return max(1, int(os.environ.get("SCREWPROP_PLOT_JOBS", min(2, os.cpu_count() or 1))))


class TaskError(RuntimeError):
    """A task that stopped with SystemExit (a study's own error exit) in a worker."""


def _call(packed):
    fn, item = packed
    try:
        return fn(item)
    except SystemExit as e:  # a worker must not exit silently: the pool would wait for it for ever
        raise TaskError(str(e)) from None


def map_ordered(fn, items, jobs=None):
    """fn(item) for every item, on `jobs` forked workers (default_jobs()), yielded in the items' order.
    `fn` must be a module-level function (it is sent to the workers by name)."""
    items = list(items)
    jobs = default_jobs() if jobs is None else max(1, jobs)
    if jobs == 1 or len(items) <= 1:
        for item in items:
            yield fn(item)
        return
    with multiprocessing.get_context("fork").Pool(min(jobs, len(items))) as pool:
        yield from pool.imap(_call, [(fn, item) for item in items])
