import pytest

from llmmap.errors import TranslationError
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_goal
from llmmap.problem.translator import translate_goal
from llmmap.scene.camera import bbox_for
from llmmap.scene.model import Human, PointKind, Position, Scene, SceneObject, ScenePoint
from llmmap.tasks.registry import FAMILIES, generate


@pytest.mark.parametrize("family", FAMILIES)
def test_the_true_goal_is_recovered_for_fifty_seeds(family):
    for seed in range(50):
        task = generate(family, seed)
        goal = translate_goal(task.scene, task.instruction)
        # A goal is a conjunction: the same atoms in any order, none twice.
        assert sorted(goal) == sorted(parse_goal(task.goal_pddl)), task.instruction


def test_the_serve_goals_come_in_the_generators_order():
    for family in ("servewater", "servefruit"):
        task = generate(family, 0)
        assert translate_goal(task.scene, task.instruction) == parse_goal(task.goal_pddl)


COLOURS = ("red", "blue", "green", "yellow", "white", "black")


def block_scene(colours: tuple[str, ...] = COLOURS) -> Scene:
    blocks = tuple(
        SceneObject(
            name=f"{c}_block",
            kind="block",
            color=c,
            position=Position(x=0.5, y=0.5 - 0.2 * i),
            bbox=bbox_for(Position(x=0.5, y=0.5 - 0.2 * i), 0.05),
        )
        for i, c in enumerate(colours)
    )
    tray = ScenePoint(
        name="tray", kind=PointKind.TRAY, label="the tray", position=Position(x=0.85, y=0)
    )
    return Scene(objects=blocks, points=(tray,), human=Human(position=Position(x=1.25, y=0)))


def piles_goal(*piles: str, on_tray: bool = True) -> list[Atom]:
    """Piles written bottom first, as 'red blue green'; a pile stands on the tray only when
    the words name it (the goal conventions: a tower with no point named has no point)."""
    atoms = []
    for pile in piles:
        names = [f"{c}_block" for c in pile.split()]
        if on_tray:
            atoms.append(Atom("object_at_point", (names[0], "tray")))
        atoms += [Atom("on", (up, down)) for down, up in zip(names, names[1:], strict=False)]
        atoms.append(Atom("is_free", (names[-1],)))
    return sorted(atoms)


# Written by hand, in words the generator's templates do not use.  A third entry False: no
# point is named, so by the goal conventions the piles stand wherever they are built.
HAND_WRITTEN_STACKS = [
    (
        "Could you put the red block on the tray, and then the blue block on top of it?",
        ["red blue"],
    ),
    (
        "I'd like a tower: green at the very bottom, white in the middle and yellow at the top.",
        ["green white yellow"],
        False,
    ),
    (
        "The blue block goes under the red one, and the red one under the green one.",
        ["blue red green"],
        False,
    ),
    (
        "Make two stacks in front of the person: black on top of white, and yellow by itself.",
        ["white black", "yellow"],
        False,
    ),
    ("Pile the blocks up on the tray, top to bottom: white, green, red.", ["red green white"]),
    (
        "First the yellow cube on the tray; next the black cube onto it; finally the blue cube "
        "onto that.",
        ["yellow black blue"],
    ),
    (
        "Build two towers for the human on the tray: red atop blue atop green, and another one "
        "with just white.",
        ["green blue red", "white"],
    ),
    ("Place green on the tray, white on green, and black on white.", ["green white black"]),
    # A plain list with no word for its direction is read in building order.
    ("Make a tower out of the yellow, black and white blocks.", ["yellow black white"], False),
    ("Stack the bricks from the bottom up: black, red, yellow.", ["black red yellow"], False),
    (
        "A column of blue supporting white, please, next to a single pile of green.",
        ["blue white", "green"],
        False,
    ),
]


def test_the_papers_own_example():
    scene = block_scene(("yellow", "red", "purple", "black", "green"))
    text = (
        "the task is to stack the selected five blocks in two piles on the tray right in front of "
        "the human, where one pile is yellow over red over purple over black and one pile is green"
    )
    assert sorted(translate_goal(scene, text)) == piles_goal("black purple red yellow", "green")


@pytest.mark.parametrize("case", HAND_WRITTEN_STACKS)
def test_hand_written_stacking_instructions(case):
    text, piles, *on_tray = case
    assert sorted(translate_goal(block_scene(), text)) == piles_goal(*piles, on_tray=on_tray == [])


WATER_GOAL = [
    Atom("has_water", ("yellow_cup",)),
    Atom("object_at_point", ("blue_cup", "store_point")),
    Atom("is_free", ("blue_cup",)),
    Atom("object_at_point", ("yellow_cup", "serve_point")),
]


@pytest.mark.parametrize(
    "text",
    [
        "Could you fill the yellow mug using the water in the blue mug? Afterwards return the blue "
        "mug to the brown box, and pass the yellow mug to the guest.",
        "Transfer the water out of the blue cup into the yellow one. Then the yellow one goes to "
        "the user, while the blue cup is stored on the brown box.",
        "Give the person a drink in the yellow glass, using the water from the blue glass; the "
        "blue glass goes back to the box afterwards.",
    ],
)
def test_hand_written_water_instructions(text):
    scene = generate("servewater", 4).scene
    assert list(translate_goal(scene, text)) == WATER_GOAL


@pytest.mark.parametrize(
    "text",
    [
        "Please load both the banana and the apple into the red bowl, then bring it over to the "
        "customer.",
        "Take the fruits, drop them in the bowl and deliver the bowl to the person.",
    ],
)
def test_hand_written_fruit_instructions(text):
    scene = generate("servefruit", 2).scene
    assert list(translate_goal(scene, text)) == [
        Atom("on", ("apple", "bowl")),
        Atom("on", ("banana", "bowl")),
        Atom("object_at_point", ("bowl", "serve_point")),
        Atom("lifting", ("bowl", "left")),
        Atom("lifting", ("bowl", "right")),
    ]


@pytest.mark.parametrize(
    ("family", "text", "message"),
    [
        (
            "stackblock-4",
            "stack the turquoise block on the red block",
            "could not place: 'turquoise block'",
        ),
        ("stackblock-4", "put the pink block on the tray", "could not place: 'pink block'"),
        ("stackblock-4", "put the mauve cube on the tray", "could not place: 'mauve cube'"),
        ("stackblock-4", "stack the red block over the florp", "could not place: 'florp'"),
        ("servewater", "pour the green cup into the yellow cup", "could not place: 'green cup'"),
        ("servefruit", "serve the pear in the bowl to the human", "could not place: 'pear'"),
        ("servewater", "florp the zingy wug", "could not place: 'florp', 'zingy', 'wug'"),
        ("servewater", "stack the red block on the tray", "the scene has none"),
        ("servewater", "pour the yellow cup into the blue cup", "yellow cup has no water"),
    ],
)
def test_what_cannot_be_placed_is_named(family, text, message):
    scene = generate(family, 0).scene
    if family.startswith("stackblock"):
        scene = block_scene()
    with pytest.raises(TranslationError, match=message):
        translate_goal(scene, text)


@pytest.mark.parametrize(
    "text",
    [
        "stack the red block on the blue block and the blue block on the red block",
        "put the red block on the tray at the top, then blue, then green",
    ],
)
def test_contradictory_piles_are_rejected(text):
    with pytest.raises(TranslationError, match="red"):
        translate_goal(block_scene(), text)
