"""Lazy, warning-free import of meshcat (pyzmq warns on import under ``-W error``)."""

from __future__ import annotations

import functools
import types
import warnings


@functools.cache
def meshcat_modules() -> types.SimpleNamespace:
    """``geometry``, ``animation``, ``visualizer`` modules and the ``Visualizer`` class of meshcat.

    The import is done once, with pyzmq's / meshcat's ``DeprecationWarning`` (``zmq.eventloop``)
    filtered locally, so that ``python -W error`` works.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat
        import meshcat.animation
        import meshcat.geometry
        import meshcat.visualizer
    return types.SimpleNamespace(
        geometry=meshcat.geometry,
        animation=meshcat.animation,
        visualizer=meshcat.visualizer,
        Visualizer=meshcat.Visualizer,
    )
