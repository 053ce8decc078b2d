"""A pinhole-like camera over the table, so generated scenes carry detector boxes.

The camera sits at the robot's head and looks along +x, down onto the table: the robot's
left (larger y) is on the image's left (smaller u), and the far edge of the table (larger x)
is near the top of the image (smaller v).  Columns are fixed by the area lines, so that a
point on a line on the table projects onto the same line in the image.
"""

from __future__ import annotations

from collections.abc import Callable

from llmmap.scene.model import AreaLines, BoundingBox, Cell, CellLine, Frozen, Position


class Camera(Frozen):
    """An affine table-to-image map: u from y through the area lines, v from x."""

    lines: AreaLines = AreaLines()
    v_near: float = 460.0  # the row of the near table edge, x = x_near
    x_near: float = 0.3
    v_per_m: float = 300.0  # rows per metre away from the robot

    @property
    def u_per_m(self) -> float:
        """Columns per metre towards the robot's right (positive: y falls as u grows)."""
        return (self.lines.right_u - self.lines.left_u) / (self.lines.left_y - self.lines.right_y)

    def project(self, position: Position) -> tuple[float, float]:
        """Return the pixel (u, v) of a point on the table."""
        u = self.lines.left_u + (self.lines.left_y - position.y) * self.u_per_m
        v = self.v_near - (position.x - self.x_near) * self.v_per_m
        return u, v

    def unproject(self, u: float, v: float, z: float = 0.83) -> Position:
        """Return the table point seen at pixel (u, v): the inverse of `project`."""
        y = self.lines.left_y - (u - self.lines.left_u) / self.u_per_m
        x = self.x_near + (self.v_near - v) / self.v_per_m
        return Position(x=round(x, 3), y=round(y, 3), z=z)

    def seen_at(self, box: BoundingBox) -> Position:
        """Where a detector box's centre lies on the table, as far as this camera tells."""
        return self.unproject(box.u_centre, box.v_centre)


DEFAULT_CAMERA = Camera()


def camera_around_y(cell: Cell, y: float) -> Camera:
    """The default camera with the image columns of the two cell lines around table y (beyond
    the outer lines, the nearest two): a line on the table is seen at its own column, so a
    box's centre lies in the area its object is in.  NICOL's scale below two lines."""
    return _camera_between(cell, lambda line: y >= line.y)


def camera_around_u(cell: Cell, u: float) -> Camera:
    """The same camera, chosen by the image column u of what it sees."""
    return _camera_between(cell, lambda line: u <= line.u)


def seen_in_cell(box: BoundingBox, cell: Cell) -> Position:
    """Where the default camera sees a box's centre, with the image columns of the cell's lines,
    so a box is placed in the area the recognizer reads for it."""
    return camera_around_u(cell, box.u_centre).seen_at(box)


def _camera_between(cell: Cell, not_beyond: Callable[[CellLine], bool]) -> Camera:
    """The camera through lines i and i + 1: the first pair whose second line the point is
    `not_beyond` (on it or left of it; the cell's lines run left to right, y falling and u
    rising), else the last pair."""
    lines = cell.lines
    if len(lines) < 2:
        return DEFAULT_CAMERA
    i = next((k for k in range(len(lines) - 2) if not_beyond(lines[k + 1])), len(lines) - 2)
    left, right = lines[i], lines[i + 1]
    return Camera(lines=AreaLines(left_y=left.y, right_y=right.y, left_u=left.u, right_u=right.u))


def bbox_for(position: Position, size: float, camera: Camera = DEFAULT_CAMERA) -> BoundingBox:
    """Return the box a detector would draw around an object `size` metres across.

    The box is centred on the object's projection, so an object close to a line gets a box
    that straddles it while its centre stays on the object's own side.  Pixels are rounded
    to a tenth, as detectors report them.
    """
    u, v = camera.project(position)
    du, dv = size / 2 * camera.u_per_m, size / 2 * camera.v_per_m
    return BoundingBox(
        u_min=round(u - du, 1),
        v_min=round(v - dv, 1),
        u_max=round(u + du, 1),
        v_max=round(v + dv, 1),
    )
