"""grasplab: grasp mechanics, synthesis and physics validation from Python.

The Rust library behind the ``simrun`` command, with numpy arrays in and out
(float64; object frame; contact normals pointing into the object; lengths in
the hand's and object's units). See docs/python.md.
"""

from ._grasplab import (  # noqa: F401
    Grasp,
    Hand,
    Mesh,
    Simulation,
    __version__,
    plan,
    quality,
    quality_batch,
    render_grasp,
    run_scene,
    validate,
)

__all__ = [
    "Grasp",
    "Hand",
    "Mesh",
    "Simulation",
    "plan",
    "quality",
    "quality_batch",
    "render_grasp",
    "run_scene",
    "validate",
]
