"""Type stubs of grasplab (the Rust module grasplab._grasplab)."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, "PathLike[str]"]
_F64 = npt.NDArray[np.float64]

def load_states(path: _Path) -> Dict[str, Any]:
    """Arrays of a `simrun run/validate --states` file (.jsonl or .npz)."""
    ...

def quality(
    points: npt.ArrayLike,
    normals: npt.ArrayLike,
    *,
    tangents: Optional[npt.ArrayLike] = None,
    mu: float = 0.5,
    model: str = "PF",
    cone_edges: int = 8,
    gamma: float = 0.0,
    Q: int = 2,
    torque_scale: Union[None, float, str] = None,
    center: Tuple[float, float, float] = (0.0, 0.0, 0.0),
    volume: bool = False,
) -> Dict[str, Any]:
    """Force closure, ε and volume of one grasp (the keys of ``simrun quality``).

    ``points``, ``normals``: (k, 3) float64, object frame, normals into the object.
    """

def quality_batch(
    points: npt.ArrayLike,
    normals: npt.ArrayLike,
    *,
    mu: float = 0.5,
    model: str = "PF",
    cone_edges: int = 8,
    gamma: float = 0.0,
    Q: int = 2,
    torque_scale: Union[None, float, str] = None,
    center: Tuple[float, float, float] = (0.0, 0.0, 0.0),
    volume: bool = False,
    threads: Optional[int] = None,
) -> Dict[str, npt.NDArray[Any]]:
    """``quality`` of N grasps, (N, k, 3) arrays, in parallel with the GIL released."""

class Hand:
    """A hand (RON hand file, URDF or MJCF), compiled once."""

    @staticmethod
    def load(
        path: _Path,
        package_root: Optional[_Path] = None,
        root: Optional[str] = None,
        palm: Optional[str] = None,
        mjcf_angle: Optional[str] = None,
    ) -> "Hand": ...
    @property
    def name(self) -> str: ...
    @property
    def fingers(self) -> List[str]: ...
    @property
    def dof(self) -> int: ...
    @property
    def joint_limits(self) -> Dict[str, _F64]:
        """finger → (n, 2) array of (min, max) per actuated joint."""
    def fk(
        self,
        joints: Optional[Mapping[str, Sequence[float]]] = None,
        palm: Optional[npt.ArrayLike] = None,
    ) -> Dict[str, _F64]:
        """finger → (n, 4, 4) world frames of its joint rows (``simrun hand --json``)."""

class Mesh:
    """A triangle mesh (STL or OBJ), scaled on load."""

    @staticmethod
    def load(path: _Path, scale: float = 1.0) -> "Mesh": ...
    @property
    def vertices(self) -> _F64: ...
    @property
    def triangles(self) -> npt.NDArray[np.int64]: ...
    @property
    def closed(self) -> bool: ...

class Grasp:
    """A planned grasp."""

    @property
    def palm_in_object(self) -> _F64:
        """4×4 palm pose in the object frame."""
    @property
    def joints(self) -> Dict[str, _F64]: ...
    @property
    def epsilon(self) -> float: ...
    @property
    def force_closure(self) -> bool: ...
    @property
    def rank(self) -> Optional[int]:
        """Rank among the planner's grasps (1 = best ε, or the most robust with
        physics in the loop); None for a given grasp."""
    @property
    def robustness(self) -> Optional[float]:
        """Robustness score of a grasp that held in physics (``plan(...,
        validate=True)``); None otherwise."""
    @property
    def contact_points(self) -> _F64: ...
    @property
    def contact_normals(self) -> _F64: ...
    def to_dict(self) -> Dict[str, Any]:
        """The grasp as ``simrun plan`` writes it."""

def plan(
    hand: Hand,
    mesh: Mesh,
    *,
    grasps: int = 10,
    seed: int = 0,
    time_budget: Optional[float] = None,
    threads: Optional[int] = None,
    validate: bool = False,
    protocol: Optional[Mapping[str, Any]] = None,
    drive: str = "auto",
    **settings: Any,
) -> List[Grasp]:
    """Ranked, distinct force-closure grasps (``simrun plan``).

    ``validate=True``: physics in the loop, as ``simrun plan`` without
    ``--no-validate`` — only the candidates that hold come back, ranked by
    robustness (``protocol``: protocol fields; ``drive``: ``"auto"``,
    ``"kinematic"`` or ``"actuated"``)."""

def validate(
    hand: Hand,
    mesh: Mesh,
    grasps: Sequence[Union[Grasp, Mapping[str, Any]]],
    *,
    protocol: Optional[Mapping[str, Any]] = None,
    drive: str = "auto",
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """The six-direction disturbance test (``simrun validate``'s JSON as a dict).

    ``drive``: ``"auto"`` (the hand's own: actuated for hands whose file rates
    or servos their joints, URDF and MJCF; kinematic for the thesis's hand
    files), ``"kinematic"`` or ``"actuated"``."""

def run_scene(path: _Path, out: Optional[_Path] = None, render: bool = False) -> Dict[str, Any]:
    """Runs a task scene; returns its result.json."""

def render_grasp(
    hand: Hand,
    mesh: Mesh,
    grasp: Union[Grasp, Mapping[str, Any]],
    size: Tuple[int, int] = (640, 480),
) -> npt.NDArray[np.uint8]:
    """(H, W, 3) RGB picture of a grasp."""

class Simulation:
    """A task scene stepped from Python (world frame, the scene's units).

    Without ``tasks`` the hand holds its initial state until commanded; with
    ``tasks=True`` the scene's task list drives it as ``simrun run`` does.
    The drive is the scene's ``hand.drive`` (``kinematic`` or ``actuated``).
    """

    def __init__(self, scene_path: _Path, tasks: bool = False) -> None: ...
    def step(
        self,
        n: int = 1,
        palm: Optional[npt.ArrayLike] = None,
        joint_targets: Optional[Mapping[str, Sequence[float]]] = None,
    ) -> None:
        """Commands the hand (palm 4×4 world pose; joint targets per finger),
        then advances ``n`` steps. ValueError for a bad command, RuntimeError
        once the watchdog has stopped the simulation."""
    def observe(self) -> Dict[str, Any]:
        """``time``, ``names``, ``poses`` (N,4,4), ``linear_velocity`` and
        ``angular_velocity`` (N,3), ``joints`` and ``joint_targets`` (finger →
        array), ``palm`` (4×4), ``links``, ``contact_forces`` (L,3) and
        ``contacts`` [(link, body, force (3,))]: normal contact forces on the
        hand's links from the other bodies in the last step."""
    def render(self, size: Tuple[int, int] = (640, 480)) -> npt.NDArray[np.uint8]:
        """(H, W, 3) RGB from the scene's camera."""
    def body(self, name: str) -> Optional[int]:
        """Body id by name (an index into ``poses``)."""
    @property
    def time(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def drive(self) -> Optional[str]: ...
    @property
    def tasks_done(self) -> bool: ...
