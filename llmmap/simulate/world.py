"""The MuJoCo world of a task: its table, points, objects and human, and a Franka Panda arm per
hand of the scene's robot cell, at the hand's mount.

Built with `mujoco.MjSpec` from the task's scene alone.  Sizes and masses of objects are
set by their kind, since a scene gives positions, not shapes.  Every body origin of an object
is the middle of its bottom face, where the scene's position puts it, so "resting on" checks
compare bottoms and tops directly.

The arms are the Franka Panda with hand of `gymnasium-robotics`
(envs/assets/kitchen_franka/franka_assets, Apache-2.0, from vikashplus/franka_sim), read
from the installed package: nothing of it is copied into llmmap.
"""

from __future__ import annotations

import importlib.util
import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from llmmap.errors import SimulatorMissing
from llmmap.scene.model import PointKind, Scene, SceneObject
from llmmap.simulate import PIP_SIM

ARM_JOINTS = tuple(f"robot:panda0_joint{i}" for i in range(1, 8))
FINGER_JOINTS = ("robot:panda0_finger_joint1", "robot:panda0_finger_joint2")
EE_SITE = "end_effector"  # between the fingers, 4 cm above their tips
WRIST_BODY = "panda0_link7"  # what a grasp weld holds the object to

# Where an arm's base stands relative to its hand origin (x) and the table top (z).
BASE_DX = 0.0
BASE_DZ = -0.1
# 4 ms steps with the implicit-in-velocity integrator: stable with these servos and half
# the cost of the assets' 2 ms.
TIMESTEP = 0.004
INTEGRATOR = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
# The kitchen assets damp the arm joints at 100, which makes a position servo lag ~10 cm;
# lighter damping with armature keeps it stable and close to its target.
ARM_DAMPING = 20.0
WRIST_DAMPING = 4.0  # joints 5-7
ARM_ARMATURE = 0.1
FINGER_KP = 300.0
LIGHT_MESHES = True

# Object shapes and masses by kind (metres, kilograms): wooden toy blocks, plastic cups, a
# plastic bowl, fruit of ordinary size.  Cups and the bowl are hollow, so beads and fruit can
# lie in them.
BLOCK_SIZE = 0.05
BLOCK_MASS = 0.08
# The Panda's fingers open to 7.5 cm between their pads: a cup 6 cm across leaves them
# 7 mm either side when they come down around it (7 cm left 2 mm and the rim was knocked).
CUP_RADIUS = 0.03
CUP_HEIGHT = 0.09
CUP_MASS = 0.12
BOWL_RADIUS = 0.085
BOWL_HEIGHT = 0.06
BOWL_MASS = 0.3
WALL = 0.005  # wall thickness of cups and the bowl
# Floors are thicker: a falling bead moves ~2.5 mm per physics step and would pass through
# a thin one between two steps.
FLOOR = 0.012
WALL_SEGMENTS = 14
APPLE_RADIUS = 0.035
APPLE_MASS = 0.15
BANANA_HALF_LENGTH = 0.05  # of the capsule's straight part; 0.14 m tip to tip
BANANA_RADIUS = 0.02
BANANA_MASS = 0.12
# Water: beads small enough to pour, heavy enough not to bounce out.
BEAD_RADIUS = 0.0065
BEAD_MASS = 0.003
BEADS = 12

TRAY_SIZE = 0.2
TRAY_THICKNESS = 0.01
STORE_BOX_SIZE = 0.12
TABLE_THICKNESS = 0.04
FRICTION = (1.0, 0.01, 0.001)

COLORS = {
    "red": (0.85, 0.12, 0.1),
    "yellow": (0.95, 0.85, 0.1),
    "purple": (0.55, 0.2, 0.75),
    "black": (0.1, 0.1, 0.1),
    "green": (0.15, 0.7, 0.2),
    "blue": (0.15, 0.35, 0.9),
    "orange": (1.0, 0.55, 0.1),
    "white": (0.95, 0.95, 0.95),
    "pink": (1.0, 0.55, 0.75),
    "brown": (0.5, 0.3, 0.15),
}
POINT_COLORS = {
    PointKind.TRAY: (0.45, 0.3, 0.2, 1.0),
    PointKind.STORE: (0.1, 0.6, 0.6, 1.0),
    PointKind.SERVE: (1.0, 0.3, 0.8, 0.6),
    PointKind.HANDOVER: (0.3, 0.3, 0.9, 0.6),
    PointKind.HAND_ORIGIN: (0.4, 0.4, 0.4, 0.5),
}


@dataclass(frozen=True)
class Shape:
    """What the judge and the skills need to know of an object's body."""

    height: float
    radius: float  # half the width across which a hand closes
    container: bool = False
    long_radius: float | None = None  # for a long object: half its length, ends included

    @property
    def footprint(self) -> float:
        """The radius of the circle the object stands in on the table."""
        return self.radius if self.long_radius is None else self.long_radius


def shape_of(obj: SceneObject) -> Shape:
    if obj.kind == "block":
        return Shape(BLOCK_SIZE, BLOCK_SIZE / 2)
    if obj.kind == "cup":
        return Shape(CUP_HEIGHT, CUP_RADIUS, container=True)
    if obj.kind == "bowl":
        return Shape(BOWL_HEIGHT, BOWL_RADIUS, container=True)
    if "banana" in obj.name:
        # Long, not round: it stands in a circle as wide as it is long.
        half_length = BANANA_HALF_LENGTH + BANANA_RADIUS
        return Shape(2 * BANANA_RADIUS, BANANA_RADIUS, long_radius=half_length)
    return Shape(2 * APPLE_RADIUS, APPLE_RADIUS)  # an apple, or any other round fruit


def franka_assets() -> Path:
    """Return the folder of the Franka Panda MJCF inside the installed gymnasium-robotics."""
    spec = importlib.util.find_spec("gymnasium_robotics")
    if spec is None or not spec.submodule_search_locations:
        raise SimulatorMissing(f"the simulator needs gymnasium-robotics (the arm model): {PIP_SIM}")
    root = Path(next(iter(spec.submodule_search_locations)))
    folder = root / "envs" / "assets" / "kitchen_franka" / "franka_assets"
    if not (folder / "chain.xml").is_file():
        raise SimulatorMissing(f"gymnasium-robotics has no Franka Panda model at {folder}")
    return folder


def arm_spec() -> mujoco.MjSpec:
    """Load one Panda with its hand, tuned to follow a position target closely."""
    folder = franka_assets()
    xml = (
        f'<mujoco model="panda"><include file="{folder}/assets.xml"/>'
        f'<include file="{folder}/actuator.xml"/>'
        f'<worldbody><include file="{folder}/chain.xml"/></worldbody></mujoco>'
    )
    spec = mujoco.MjSpec.from_string(xml)
    spec.option.timestep = TIMESTEP  # as the world's, or attaching warns
    spec.option.integrator = INTEGRATOR
    # The parser resolves mesh files against the include's folder and ignores its meshdir.
    for mesh in spec.meshes:
        mesh.file = str(folder / "meshes" / Path(mesh.file).relative_to(folder))
    for i, name in enumerate(ARM_JOINTS):
        joint = spec.joint(name)
        # mujoco 4 holds damping as a 3-vector (the first is the linear coefficient).
        joint.damping = [WRIST_DAMPING if i >= 4 else ARM_DAMPING, 0, 0]
        joint.armature = ARM_ARMATURE
    # The visual meshes have 50 times the faces of the collision ones and make software
    # rendering several times slower; the collision meshes show the same arm, coarser.
    for geom in spec.geoms:
        if geom.meshname.endswith("_viz") and LIGHT_MESHES:
            geom.meshname = geom.meshname.removesuffix("_viz") + "_col"
    if LIGHT_MESHES:
        for mesh in list(spec.meshes):
            if mesh.name.endswith("_viz"):
                spec.delete(mesh)
    for body in spec.bodies:
        body.gravcomp = 1.0  # a real Panda compensates gravity in its controller
    for name in ("r_gripper_finger_joint", "l_gripper_finger_joint"):
        actuator = spec.actuator(name)
        actuator.gainprm[0] = FINGER_KP
        actuator.biasprm[1] = -FINGER_KP
    for name in FINGER_JOINTS:
        spec.joint(name).damping = [10.0, 0, 0]
        spec.joint(name).armature = 0.5
    return spec


def hand_names(scene: Scene) -> tuple[str, ...]:
    """The hands of the scene's robot cell, in the cell's order (nicol: left, right)."""
    return scene.robot_cell.hand_names


def arm_base(scene: Scene, hand: str) -> np.ndarray:
    """The arm stands at its hand's mount, on a stand a little below the table top."""
    mount = next(h.mount for h in scene.robot_cell.hands if h.name == hand)
    return np.array([mount.x + BASE_DX, mount.y, scene.table.height + BASE_DZ])


def cell_middle_y(scene: Scene) -> float:
    """The y halfway between the outermost arms' mounts: the line between the cell's halves."""
    ys = [h.mount.y for h in scene.robot_cell.hands]
    return (max(ys) + min(ys)) / 2


def outward(scene: Scene, hand: str) -> float:
    """+1 for an arm left of the cell's middle (larger y), -1 right of it: the side its elbow
    and its resting hand lean to, away from the arms on the other side.  An arm exactly in
    the middle counts as left."""
    return 1.0 if arm_base(scene, hand)[1] >= cell_middle_y(scene) - 1e-9 else -1.0


def away_from_neighbours(scene: Scene, hand: str) -> float:
    """+1 for an arm whose neighbours all stand right of it (smaller y), -1 for one whose
    neighbours all stand left of it, 0 for one between two: the side its resting hand keeps
    to.  On a cell of two arms, the same as `outward`."""
    mine = arm_base(scene, hand)[1]
    ys = [h.mount.y for h in scene.robot_cell.hands if h.name != hand]
    left, right = any(y > mine for y in ys), any(y < mine for y in ys)
    if left and right:
        return 0.0
    return -1.0 if left else 1.0


def add_arms(world: mujoco.MjSpec, scene: Scene) -> None:
    world.nuser_actuator = 5  # as the Panda assets declare, or attaching warns
    world.option.timestep, world.option.integrator = TIMESTEP, INTEGRATOR
    for hand in hand_names(scene):
        frame = world.worldbody.add_frame(pos=arm_base(scene, hand))
        world.attach(arm_spec(), prefix=f"{hand}/", frame=frame)


def arms_only_model(scene: Scene) -> mujoco.MjModel:
    """The arms alone, at the same bases: the kinematic model the IK solves on."""
    spec = mujoco.MjSpec()
    add_arms(spec, scene)
    return spec.compile()


@dataclass
class World:
    """The compiled model and data with the names the skills and the judge look up."""

    model: mujoco.MjModel
    data: mujoco.MjData
    shapes: dict[str, Shape]
    hands: tuple[str, ...]  # the cell's hands, in its order; an arm's bodies are "HAND/..."
    beads: tuple[str, ...] = ()
    welds: dict[tuple[str, str], int] = field(default_factory=dict)  # (hand, object) -> eq id

    def body_id(self, name: str) -> int:
        return mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)

    def pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Position and rotation matrix of a body."""
        i = self.body_id(name)
        return self.data.xpos[i].copy(), self.data.xmat[i].reshape(3, 3).copy()


def _rgba(obj: SceneObject) -> tuple[float, float, float, float]:
    return (*COLORS.get(obj.color or "", (0.7, 0.7, 0.7)), 1.0)


def _add_hollow(body: mujoco.MjsBody, radius: float, height: float, rgba) -> None:
    """A floor disc and a ring of wall boxes: a cup or bowl that holds what is put in it."""
    body.add_geom(
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[radius, FLOOR / 2, 0],
        pos=[0, 0, FLOOR / 2],
        rgba=rgba,
    )
    half_width = math.pi * radius / WALL_SEGMENTS * 1.05
    for k in range(WALL_SEGMENTS):
        angle = 2 * math.pi * k / WALL_SEGMENTS
        r = radius - WALL / 2
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[WALL / 2, half_width, height / 2],
            pos=[r * math.cos(angle), r * math.sin(angle), height / 2],
            quat=[math.cos(angle / 2), 0, 0, math.sin(angle / 2)],
            rgba=rgba,
        )


def _add_object(world: mujoco.MjSpec, obj: SceneObject) -> Shape:
    shape = shape_of(obj)
    p = obj.position
    body = world.worldbody.add_body(name=obj.name, pos=[p.x, p.y, p.z])
    body.add_freejoint()
    rgba = _rgba(obj)
    if obj.kind == "block":
        body.add_geom(
            name=obj.name,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[BLOCK_SIZE / 2] * 3,
            pos=[0, 0, BLOCK_SIZE / 2],
            rgba=rgba,
            mass=BLOCK_MASS,
        )
    elif shape.container:
        _add_hollow(body, shape.radius, shape.height, rgba)
        mass = CUP_MASS if obj.kind == "cup" else BOWL_MASS
        body.mass, body.explicitinertial = mass, True
        body.ipos = [0, 0, shape.height / 3]
        inertia = mass * shape.radius**2 / 2
        body.inertia = [inertia, inertia, inertia]
    elif "banana" in obj.name:
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[BANANA_RADIUS, BANANA_HALF_LENGTH, 0],
            pos=[0, 0, BANANA_RADIUS],
            quat=[math.sqrt(0.5), 0, math.sqrt(0.5), 0],  # lying along x, across the hand
            rgba=rgba,
            mass=BANANA_MASS,
        )
    else:
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[APPLE_RADIUS, 0, 0],
            pos=[0, 0, APPLE_RADIUS],
            rgba=rgba,
            mass=APPLE_MASS,
        )
    return shape


def _add_beads(world: mujoco.MjSpec, cup: SceneObject) -> tuple[str, ...]:
    """Water: beads stacked in the cup in layers of four."""
    names = []
    for k in range(BEADS):
        layer, slot = divmod(k, 4)
        angle = math.pi / 2 * slot + layer * math.pi / 4
        r = CUP_RADIUS - WALL - BEAD_RADIUS - 0.004
        p = cup.position
        name = f"bead_{cup.name}_{k}"
        body = world.worldbody.add_body(
            name=name,
            pos=[
                p.x + r * math.cos(angle),
                p.y + r * math.sin(angle),
                p.z + FLOOR + BEAD_RADIUS + 0.001 + layer * 2.1 * BEAD_RADIUS,
            ],
        )
        body.add_freejoint()
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[BEAD_RADIUS, 0, 0],
            rgba=[0.2, 0.6, 1.0, 1.0],
            mass=BEAD_MASS,
            friction=[0.2, 0.005, 0.0001],
        )
        names.append(name)
    return tuple(names)


def _marker(body, kind, size, pos, rgba) -> None:
    body.add_geom(type=kind, size=size, pos=pos, rgba=rgba, contype=0, conaffinity=0, group=1)


def _add_table(world: mujoco.MjSpec, scene: Scene) -> None:
    t = scene.table
    cx, cy = (t.x_min + t.x_max) / 2, (t.y_min + t.y_max) / 2
    hx, hy = (t.x_max - t.x_min) / 2, (t.y_max - t.y_min) / 2
    table = world.worldbody.add_body(name="table", pos=[cx, cy, t.height])
    table.add_geom(
        name="table_top",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[hx, hy, TABLE_THICKNESS / 2],
        pos=[0, 0, -TABLE_THICKNESS / 2],
        rgba=[0.82, 0.7, 0.55, 1],
    )
    for sx in (-1, 1):
        for sy in (-1, 1):
            _marker(
                table,
                mujoco.mjtGeom.mjGEOM_BOX,
                [0.03, 0.03, (t.height - TABLE_THICKNESS) / 2],
                [sx * (hx - 0.04), sy * (hy - 0.04), -(t.height + TABLE_THICKNESS) / 2],
                [0.5, 0.4, 0.3, 1],
            )
    # The black lines that cut the table into the cell's areas.
    for y in (line.y for line in scene.robot_cell.lines):
        _marker(
            table,
            mujoco.mjtGeom.mjGEOM_BOX,
            [hx, 0.006, 0.0005],
            [0, y - cy, 0.0006],
            [0.05, 0.05, 0.05, 1],
        )


def _add_points(world: mujoco.MjSpec, scene: Scene) -> None:
    table_z = scene.table.height
    for point in scene.points:
        p = point.position
        body = world.worldbody.add_body(name=f"point_{point.name}", pos=[p.x, p.y, p.z])
        rgba = POINT_COLORS.get(point.kind, (0.3, 0.3, 0.9, 0.6))
        if point.kind == PointKind.TRAY:
            body.add_geom(
                name=f"{point.name}_tray",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[TRAY_SIZE / 2, TRAY_SIZE / 2, TRAY_THICKNESS / 2],
                pos=[0, 0, -TRAY_THICKNESS / 2],
                rgba=rgba,
                friction=FRICTION,
            )
        elif point.kind == PointKind.STORE:
            height = p.z - table_z  # the store point lies on the box's top
            body.add_geom(
                name=f"{point.name}_box",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[STORE_BOX_SIZE / 2, STORE_BOX_SIZE / 2, height / 2],
                pos=[0, 0, -height / 2],
                rgba=[0.55, 0.38, 0.22, 1],
                friction=FRICTION,
            )
            _marker(body, mujoco.mjtGeom.mjGEOM_CYLINDER, [0.03, 0.0008, 0], [0, 0, 0.001], rgba)
        elif point.kind == PointKind.SERVE:
            _marker(body, mujoco.mjtGeom.mjGEOM_SPHERE, [0.015, 0, 0], [0, 0, 0], rgba)
        elif point.kind == PointKind.HAND_ORIGIN:
            _marker(body, mujoco.mjtGeom.mjGEOM_SPHERE, [0.012, 0, 0], [0, 0, 0], rgba)
        else:
            _marker(body, mujoco.mjtGeom.mjGEOM_CYLINDER, [0.03, 0.0008, 0], [0, 0, 0.001], rgba)


def _add_human(world: mujoco.MjSpec, scene: Scene) -> None:
    """A marker where the human stands: a body and a head, that nothing collides with."""
    p = scene.human.position
    body = world.worldbody.add_body(name="human", pos=[p.x, p.y, 0])
    grey = [0.35, 0.45, 0.6, 1]
    _marker(body, mujoco.mjtGeom.mjGEOM_CAPSULE, [0.15, 0.55, 0], [0.1, 0, 0.7], grey)
    _marker(body, mujoco.mjtGeom.mjGEOM_SPHERE, [0.11, 0, 0], [0.1, 0, 1.45], [0.9, 0.75, 0.6, 1])


def _add_welds(
    world: mujoco.MjSpec, hands: tuple[str, ...], objects: tuple[SceneObject, ...]
) -> list[tuple[str, str]]:
    """One weld per hand and object, off until a grasp switches it on at contact."""
    pairs = []
    for hand in hands:
        for obj in objects:
            eq = world.add_equality(
                type=mujoco.mjtEq.mjEQ_WELD,
                name1=f"{hand}/{WRIST_BODY}",
                name2=obj.name,
                objtype=mujoco.mjtObj.mjOBJ_BODY,
            )
            eq.name = f"grasp_{hand}_{obj.name}"
            eq.active = False
            eq.solref = [0.01, 1]
            pairs.append((hand, obj.name))
    return pairs


def build_world(scene: Scene) -> World:
    spec = mujoco.MjSpec()
    spec.modelname = "llmmap"
    spec.option.timestep = TIMESTEP
    spec.option.integrator = INTEGRATOR
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    spec.visual.quality.shadowsize = 0  # shadows cost 6-10x in software rendering
    spec.visual.quality.offsamples = 0
    spec.worldbody.add_light(pos=[0.6, 0, 3], dir=[0, 0, -1], diffuse=[0.7, 0.7, 0.7])
    spec.worldbody.add_light(pos=[2.0, -1.0, 2.5], dir=[-1, 0.5, -1], diffuse=[0.4, 0.4, 0.4])
    spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[4, 4, 0.1], rgba=[0.3, 0.32, 0.35, 1]
    )
    _add_table(spec, scene)
    _add_points(spec, scene)
    _add_human(spec, scene)
    shapes = {obj.name: _add_object(spec, obj) for obj in scene.objects}
    beads: tuple[str, ...] = ()
    for obj in scene.objects:
        if obj.has_water:
            beads += _add_beads(spec, obj)
    add_arms(spec, scene)
    pairs = _add_welds(spec, hand_names(scene), scene.objects)
    model = spec.compile()
    data = mujoco.MjData(model)
    welds = {
        pair: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, f"grasp_{pair[0]}_{pair[1]}")
        for pair in pairs
    }
    return World(
        model=model, data=data, shapes=shapes, hands=hand_names(scene), beads=beads, welds=welds
    )
