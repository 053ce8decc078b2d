"""Where on the table the simulated arms can bring their hand pointing down.

    python benchmarks/sim_reach.py            # map at block-grasp height, both arms

For a grid over the table of a paper instance (the bases stand at the hand origins, the same
in every instance), solves the IK from the arm's ready pose for a hand pointing down with the
fingers' middle at a height above the table (default 6.2 cm: a block's grasp), trying four
headings, and marks a cell reached when the solution is within the simulator's reach
tolerances (2 cm, 20 degrees).  Prints the map per arm and, over the 80 paper instances, how
many objects start where neither arm reaches.  Writes JSON.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
from pydantic import BaseModel

from llmmap.simulate.ik import DualArmIK, Pose
from llmmap.simulate.runner import REACH_ANGLE_TOL, REACH_TOL
from llmmap.simulate.skills import top_down
from llmmap.tasks.registry import PAPER_FAMILIES, generate

HEADINGS = (0.0, math.pi / 4, math.pi / 2, -math.pi / 4)


class ReachMap(BaseModel):
    hand: str
    height: float
    xs: list[float]
    ys: list[float]
    reached: list[list[bool]]  # [x][y]


def reached(ik: DualArmIK, hand: str, at: np.ndarray) -> bool:
    for yaw in HEADINGS:
        solution = ik.solve_from(hand, ik.home[hand], Pose(at, top_down(yaw)))
        if solution and solution[1] <= REACH_TOL and solution[2] <= REACH_ANGLE_TOL:
            return True
    return False


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--height", type=float, default=0.062)
    parser.add_argument("--step", type=float, default=0.05)
    parser.add_argument("--out", default="bench-sim-reach.json")
    args = parser.parse_args()
    scene = generate("stackblock-4", 0).scene
    table = scene.table
    ik = DualArmIK(scene)
    xs = [round(x, 3) for x in np.arange(table.x_min + 0.025, table.x_max, args.step)]
    ys = [round(y, 3) for y in np.arange(table.y_min + 0.025, table.y_max, args.step)]
    maps = []
    for hand in ik.hands:
        grid = [
            [reached(ik, hand, np.array([x, y, table.height + args.height])) for y in ys]
            for x in xs
        ]
        maps.append(ReachMap(hand=hand, height=args.height, xs=xs, ys=ys, reached=grid))
        print(f"\n{hand} arm, hand {args.height * 100:.1f} cm above the table "
              f"(o reached, . not; rows x, columns y from {ys[0]} to {ys[-1]})")
        for x, row in zip(xs, grid, strict=True):
            print(f"x={x:.3f} " + "".join("o" if r else "." for r in row))
    either = np.logical_or(*(np.array(m.reached) for m in maps))
    outside = []
    for family in PAPER_FAMILIES:
        for seed in range(20):
            for obj in generate(family, seed).scene.objects:
                i = int(np.argmin([abs(x - obj.position.x) for x in xs]))
                j = int(np.argmin([abs(y - obj.position.y) for y in ys]))
                if not either[i, j]:
                    outside.append(f"{family} {seed} {obj.name}")
    print(f"\ncells reached: left {np.sum(maps[0].reached)}, right {np.sum(maps[1].reached)}, "
          f"either {int(either.sum())} of {either.size}")
    print(f"objects of the 80 paper instances starting where neither arm reaches: {len(outside)}")
    for line in outside:
        print("  " + line)
    with open(args.out, "w") as f:
        json.dump({"maps": [m.model_dump() for m in maps], "unreached_objects": outside}, f)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
