"""The built-in reader, one kind of sentence at a time, against the goal conventions.

Scenes (areas as the recognizer finds them):
- servewater 4: blue cup (water) left, yellow cup right; store point (brown box) left
- servefruit 2: apple left, banana right, bowl (bulky) right; table_centre in the middle
- stackblock-4 2: red and yellow blocks left, pink in the middle, purple right; tray
- rearrange 0: green block and pink cup left, yellow and blue cups right; cork mat and
  wooden board left, rubber mat and metal plate right
- stackblock-5 3: white block left, black and pink in the middle, purple and green right; tray
"""

import pytest

from llmmap.errors import TranslationError
from llmmap.pddl.parser import parse_goal
from llmmap.problem.reader import READS, translate_goal
from llmmap.tasks.registry import generate

SCENES = {
    "water": ("servewater", 4),
    "fruit": ("servefruit", 2),
    "blocks": ("stackblock-4", 2),
    "mats": ("rearrange", 0),
    "five": ("stackblock-5", 3),
}


def read(scene: str, text: str) -> list:
    return sorted(translate_goal(generate(*SCENES[scene]).scene, text))


def goal(text: str) -> list:
    return sorted(parse_goal(f"(and {text})"))


CASES = [
    # pour / fill
    ("water", "pour the water from the blue cup into the yellow cup", "(has_water yellow_cup)"),
    ("water", "Could you fill up the yellow mug from the blue one?", "(has_water yellow_cup)"),
    ("water", "empty the blue cup's water into the other cup", "(has_water yellow_cup)"),
    # give / hand / serve / bring
    ("water", "hand the person the yellow mug", "(object_at_point yellow_cup serve_point)"),
    ("water", "bring the yellow cup over", "(object_at_point yellow_cup serve_point)"),
    (
        "fruit",
        "give the bowl to the user",
        "(object_at_point bowl serve_point) (lifting bowl left) (lifting bowl right)",
    ),
    # put back / store on a point
    ("water", "put the blue cup away", "(object_at_point blue_cup store_point) (is_free blue_cup)"),
    (
        "water",
        "store the cup on the left on the brown box",
        "(object_at_point blue_cup store_point) (is_free blue_cup)",
    ),
    ("fruit", "put the apple back", "(object_at_point apple apple_spot) (is_free apple)"),
    (
        "water",
        "put the yellow cup back where it was",
        "(object_at_point yellow_cup yellow_cup_spot) (is_free yellow_cup)",
    ),
    # push / slide to an area or a point
    ("fruit", "push the bowl to the middle", "(object_at_area bowl overlap_area)"),
    ("fruit", "slide the bowl to the table centre", "(object_at_point bowl table_centre)"),
    # lift / hold
    ("fruit", "lift the bowl", "(lifting bowl left) (lifting bowl right)"),
    ("fruit", "pick up the banana", "(lifting banana right)"),
    ("blocks", "hold the block in the middle", "(lifting pink_block left)"),
    ("water", "hold the blue cup in the right hand", "(lifting blue_cup right)"),
    (
        "water",
        "lift the yellow cup with both hands",
        "(lifting yellow_cup left) (lifting yellow_cup right)",
    ),
    # X at / to an area
    (
        "fruit",
        "move the apple to the right side",
        "(object_at_area apple right_area) (is_free apple)",
    ),
    ("fruit", "move the bowl to the left area", "(object_at_area bowl left_area)"),
    # X in Y, X on Y, towers
    (
        "fruit",
        "the apple goes into the bowl. So does the banana.",
        "(on apple bowl) (on banana bowl)",
    ),
    (
        "blocks",
        "put the red block on top of the purple block",
        "(on red_block purple_block) (is_free red_block)",
    ),
    (
        "blocks",
        "stack red on yellow on pink on the tray",
        "(object_at_point pink_block tray) (on yellow_block pink_block) "
        "(on red_block yellow_block) (is_free red_block)",
    ),
    (
        "blocks",
        "Place the red block on the yellow block. Then place the purple block on the red block.",
        "(on red_block yellow_block) (on purple_block red_block) (is_free purple_block)",
    ),
    (
        "blocks",
        "I want two towers on the tray: red on purple, and yellow on pink.",
        "(object_at_point purple_block tray) (on red_block purple_block) (is_free red_block) "
        "(object_at_point pink_block tray) (on yellow_block pink_block) (is_free yellow_block)",
    ),
    (
        "blocks",
        "put the red block on the yellow block and then the purple block",
        "(on red_block yellow_block) (on purple_block red_block) (is_free purple_block)",
    ),
    (
        "blocks",
        "Place the yellow block onto the tray. Now put the red block on top of it. Finally add "
        "the pink block on top.",
        "(object_at_point yellow_block tray) (on red_block yellow_block) (on pink_block red_block) "
        "(is_free pink_block)",
    ),
    (
        "blocks",
        "put the red block on the yellow block, and the pink block on the purple block",
        "(on red_block yellow_block) (is_free red_block) (on pink_block purple_block) "
        "(is_free pink_block)",
    ),
    # several at once, mixed
    (
        "blocks",
        "put the pink block on the tray, then the purple block on it, and lift the red block",
        "(object_at_point pink_block tray) (on purple_block pink_block) (is_free purple_block) "
        "(lifting red_block left)",
    ),
    (
        "mats",
        "put the green block on the rubber mat, the blue cup on the cork mat and the pink cup in "
        "the right area",
        "(object_at_point green_block rubber_mat) (is_free green_block) (object_at_point blue_cup "
        "cork_mat) (is_free blue_cup) (object_at_area pink_cup right_area) (is_free pink_cup)",
    ),
    (
        "fruit",
        "put the banana in the bowl, then push it to the middle and serve it",
        "(on banana bowl) (object_at_area bowl overlap_area) (object_at_point bowl serve_point) "
        "(lifting bowl left) (lifting bowl right)",
    ),
    # a grasp then a placement is the placement only; holding said in other words
    (
        "blocks",
        "take the red block and put it on the purple block",
        "(on red_block purple_block) (is_free red_block)",
    ),
    (
        "blocks",
        "pick up the red block and place it onto the tray",
        "(object_at_point red_block tray) (is_free red_block)",
    ),
    (
        "blocks",
        "take the red and yellow blocks and put them on the tray",
        "(object_at_point red_block tray) (is_free red_block) "
        "(object_at_point yellow_block tray) (is_free yellow_block)",
    ),
    (
        "five",
        "grab the green block and hold it with the left hand",
        "(lifting green_block left)",
    ),
    ("fruit", "take the apple in your right hand", "(lifting apple right)"),
    (
        "fruit",
        "hold the apple with your right hand and keep holding it",
        "(lifting apple right)",
    ),
    ("blocks", "keep the red block in the air", "(lifting red_block left)"),
    (
        "water",
        "give the blue mug to whoever is sitting at the table",
        "(object_at_point blue_cup serve_point)",
    ),
    # a cup that has water is a fill
    ("water", "make sure the yellow cup has water in it", "(has_water yellow_cup)"),
    (
        "water",
        "fill up the yellow cup with the blue cup's water, then hand it over",
        "(has_water yellow_cup) (object_at_point yellow_cup serve_point)",
    ),
    # a cup that needs water is poured into
    ("water", "the yellow cup needs water; pour it from the blue cup", "(has_water yellow_cup)"),
    # particles relative clauses and it named outside the pile
    (
        "blocks",
        "hand over the pink block at handover point 1",
        "(object_at_point pink_block handover_1) (is_free pink_block)",
    ),
    (
        "blocks",
        "put the block that is in the middle on the tray",
        "(object_at_point pink_block tray) (is_free pink_block)",
    ),
    (
        "blocks",
        "move the purple block to the middle and put the red block on it",
        "(object_at_area purple_block overlap_area) (on red_block purple_block) (is_free "
        "red_block)",
    ),
    # side by side then stacked after all is one pile
    (
        "blocks",
        "put the red block and the yellow block on the tray, with the yellow one on top of the "
        "red one",
        "(object_at_point red_block tray) (on yellow_block red_block) (is_free yellow_block)",
    ),
    (
        "blocks",
        "build two towers on the tray, one of red and yellow (red at the bottom) and one of pink "
        "and purple (pink at the bottom)",
        "(object_at_point red_block tray) (on yellow_block red_block) (is_free yellow_block) "
        "(object_at_point pink_block tray) (on purple_block pink_block) (is_free purple_block)",
    ),
    # top up fills and load with puts in
    ("water", "top up the yellow cup with water from the blue cup", "(has_water yellow_cup)"),
    ("fruit", "load the bowl with the apple and the banana", "(on apple bowl) (on banana bowl)"),
    # them all with nothing named before is every block the list orders
    (
        "blocks",
        "stack them all on the tray with red at the bottom, then purple, pink, and yellow at the "
        "top",
        "(object_at_point red_block tray) (on purple_block red_block) (on pink_block "
        "purple_block) (on yellow_block pink_block) (is_free yellow_block)",
    ),
    # a clause without a verb puts or serves
    ("fruit", "apple in the bowl, please", "(on apple bowl)"),
    ("water", "yellow cup to the person, please", "(object_at_point yellow_cup serve_point)"),
    # on top then on top of that and in the order
    (
        "five",
        "stack the green block on the tray, then the pink block on top, and finally the white one "
        "on top of that",
        "(object_at_point green_block tray) (on pink_block green_block) (on white_block "
        "pink_block) (is_free white_block)",
    ),
    (
        "five",
        "stack the white, black and pink blocks on the tray in the order white, black, pink, "
        "starting from the bottom",
        "(object_at_point white_block tray) (on black_block white_block) (on pink_block "
        "black_block) (is_free pink_block)",
    ),
    # a bare grasp holds unless more is asked of the thing
    ("water", "take the blue cup", "(lifting blue_cup left)"),
    ("water", "grab the blue cup and pour it into the yellow cup", "(has_water yellow_cup)"),
    (
        "fruit",
        "grab the banana with the right hand and the apple with the left",
        "(lifting banana right) (lifting apple left)",
    ),
    # one in each hand
    (
        "water",
        "hold the yellow cup and the blue cup, one in each hand",
        "(lifting yellow_cup left) (lifting blue_cup right)",
    ),
    # states said of the end
    (
        "fruit",
        "the bowl should contain the apple and the banana",
        "(on apple bowl) (on banana bowl)",
    ),
    ("water", "the yellow cup should be full", "(has_water yellow_cup)"),
    (
        "water",
        "the person should get the yellow cup",
        "(object_at_point yellow_cup serve_point)",
    ),
    (
        "water",
        "the user should be holding the blue cup",
        "(object_at_point blue_cup serve_point)",
    ),
]


@pytest.mark.parametrize(("scene", "text", "expected"), CASES)
def test_each_kind_of_sentence_reads_as_the_conventions_say(scene, text, expected):
    assert read(scene, text) == goal(expected)


@pytest.mark.parametrize(
    ("scene", "text", "message"),
    [
        # ambiguous: the candidates are named
        ("mats", "hand the cup to the person", "could mean yellow_cup, blue_cup or pink_cup"),
        ("mats", "put the cup on the right on the cork mat", "could mean yellow_cup or blue_cup"),
        ("water", "put the blue cup on the handover point", "could mean handover_1 or handover_2"),
        # missing: what the scene has instead
        (
            "water",
            "pour the green cup into the yellow cup",
            "the scene's cups are blue_cup and yellow_cup",
        ),
        ("fruit", "put the pear in the bowl", "the scene has none; it has apple, banana and bowl"),
        ("blocks", "put the mauve block on the tray", "could not place: 'mauve block'"),
        # no serve point to hand things over at
        ("blocks", "give the red block to the person", "no serve point"),
        # words it cannot place, and what it reads
        (
            "water",
            "florp the zingy wug",
            "could not place: 'florp', 'zingy', 'wug'; the reader reads",
        ),
        ("blocks", "stack the red block on the blorp", "could not place: 'blorp'"),
        # not English
        ("water", "Stelle die blaue Tasse auf die Box", "not look like English"),
        ("water", "\u628a\u84dd\u8272\u676f\u5b50\u653e\u5728\u76d2\u5b50\u4e0a", "not in English"),
        ("water", "...", "no words"),
        ("fruit", "pour the apple into the bowl", "the apple has no water"),
        ("blocks", "stack all the blocks on the tray", "say how the blocks stand"),
    ],
)
def test_what_it_cannot_read_is_said_in_one_line(scene, text, message):
    with pytest.raises(TranslationError, match=message) as caught:
        translate_goal(generate(*SCENES[scene]).scene, text)
    assert "\n" not in str(caught.value)


def test_the_sentence_kinds_it_reads_are_listed():
    for kind in ("X on Y", "X in Y", "towers", "pour", "serve", "put X back", "push", "lift"):
        assert kind in READS


def test_it_and_them_are_the_last_things_named():
    assert read("fruit", "take the apple and the banana and drop them in the bowl") == goal(
        "(on apple bowl) (on banana bowl)"
    )
    assert read("fruit", "pick up the banana, then hold the apple too") == goal(
        "(lifting banana right) (lifting apple left)"
    )
    assert read("water", "fill the yellow cup and give it to the user") == goal(
        "(has_water yellow_cup) (object_at_point yellow_cup serve_point)"
    )


def test_names_and_point_labels_are_references():
    assert read("mats", "put green_block on rubber_mat") == goal(
        "(object_at_point green_block rubber_mat) (is_free green_block)"
    )
    assert read("water", "place the blue mug on the store point of the brown box") == goal(
        "(object_at_point blue_cup store_point) (is_free blue_cup)"
    )


def test_handover_points_by_number_or_ordinal():
    for text in ("the second handover point", "handover point two", "handover_2"):
        assert read("blocks", f"put the red block on {text}") == goal(
            "(object_at_point red_block handover_2) (is_free red_block)"
        )


def test_things_put_on_a_point_with_no_order_word_stand_side_by_side():
    assert read("blocks", "put the red block and the yellow block on the tray") == goal(
        "(object_at_point red_block tray) (is_free red_block) "
        "(object_at_point yellow_block tray) (is_free yellow_block)"
    )


def test_a_later_place_for_the_same_thing_is_the_one_meant():
    assert read("mats", "move the green block to the right, then push it back to the left") == (
        goal("(object_at_area green_block left_area)")
    )


def test_it_is_deterministic():
    text = "put the banana in the bowl, then push it to the middle and serve it"
    assert len({tuple(read("fruit", text)) for _ in range(5)}) == 1


# ---- references by property, colloquial people, "for me" ---------------------------------


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "put the full cup on the brown box",
            "(object_at_point blue_cup store_point) (is_free blue_cup)",
        ),
        ("hand the empty mug to the person", "(object_at_point yellow_cup serve_point)"),
        ("give the person the cup that has water in it", "(object_at_point blue_cup serve_point)"),
        ("lift the cup with no water in it", "(lifting yellow_cup right)"),
        ("pour the full cup into the empty one", "(has_water yellow_cup)"),
        ("fill the empty cup using the one with water", "(has_water yellow_cup)"),
        (
            "put the right-hand cup on the brown box",
            "(object_at_point yellow_cup store_point) (is_free yellow_cup)",
        ),
    ],
)
def test_a_thing_is_chosen_by_its_water_or_its_side(text, expected):
    assert read("water", text) == goal(expected)


def test_big_and_small_choose_only_by_what_the_scene_records():
    assert read("fruit", "lift the big thing") == goal("(lifting bowl left) (lifting bowl right)")
    with pytest.raises(TranslationError, match="does not say which of blue_cup and yellow_cup is"):
        read("water", "lift the small cup")


@pytest.mark.parametrize(
    "person",
    [
        "the lady",
        "the guy sitting at the table",
        "the man in front of the robot",
        "me",
        "the customer",
    ],
)
def test_colloquial_words_for_the_person(person):
    assert read("water", f"pass the yellow cup to {person}") == goal(
        "(object_at_point yellow_cup serve_point)"
    )


def test_for_me_hands_over_when_grasped_and_is_politeness_otherwise():
    served = goal("(object_at_point yellow_cup serve_point)")
    assert read("water", "grab the yellow cup for me") == served
    assert read("water", "could you get me the yellow mug please") == served
    # holding is an end state: who asks, not who receives; "hold it out" offers it
    assert read("water", "hold the yellow cup for me") == goal("(lifting yellow_cup right)")
    assert read("water", "hold the yellow cup out for me") == served
    # a scene with no serve point: grasped and held with the hand of its side
    assert read("blocks", "pick up the purple block for me") == goal("(lifting purple_block right)")
    # a place named: "for me" only asks politely
    assert read("fruit", "could you put the apple in the bowl for me?") == goal("(on apple bowl)")


# ---- verb sequences, ellipsis, groups ---------------------------------------------------


def test_a_bare_place_word_is_the_place_named_before():
    for text in (
        "put the apple in the bowl, then put the banana in too",
        "put the banana in the bowl. Then put the apple in there as well",
        "place the apple into the bowl, followed by the banana",
    ):
        assert read("fruit", text) == goal("(on apple bowl) (on banana bowl)"), text


def test_every_the_rest_and_the_other_of_a_pair():
    assert read("blocks", "put every block in the middle") == goal(
        " ".join(
            f"(object_at_area {c}_block overlap_area) (is_free {c}_block)"
            for c in ("red", "yellow", "pink", "purple")
        )
    )
    assert read("blocks", "lift the red block and move the rest to the right") == goal(
        "(lifting red_block left) (object_at_area yellow_block right_area) (is_free yellow_block) "
        "(object_at_area pink_block right_area) (is_free pink_block) "
        "(object_at_area purple_block right_area) (is_free purple_block)"
    )
    with pytest.raises(TranslationError, match="say how the yellow block, pink block and purple"):
        read("blocks", "stack red on the tray and the rest next to it")


# ---- several piles on one point ---------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "build red on yellow on the tray, and put pink beside them on the tray",
            "(object_at_point yellow_block tray) (on red_block yellow_block) (is_free red_block) "
            "(object_at_point pink_block tray) (is_free pink_block)",
        ),
        (
            "stack red on yellow on the tray. Put the pink block on the tray too",
            "(object_at_point yellow_block tray) (on red_block yellow_block) (is_free red_block) "
            "(object_at_point pink_block tray) (is_free pink_block)",
        ),
        (
            "put the red and pink blocks on the tray, then put the yellow block on the red one "
            "and the purple block on the other one",
            "(object_at_point red_block tray) (on yellow_block red_block) (is_free yellow_block) "
            "(object_at_point pink_block tray) (on purple_block pink_block) (is_free purple_block)",
        ),
        (
            "two towers on the tray: red at the bottom with yellow on it, and then pink and "
            "purple from the bottom up",
            "(object_at_point red_block tray) (on yellow_block red_block) (is_free yellow_block) "
            "(object_at_point pink_block tray) (on purple_block pink_block) (is_free purple_block)",
        ),
        (
            "stack red on yellow on the tray, and another pile with pink on purple next to it",
            "(object_at_point yellow_block tray) (on red_block yellow_block) (is_free red_block) "
            "(object_at_point purple_block tray) (on pink_block purple_block) (is_free pink_block)",
        ),
        (
            "put the purple block on the tray by itself and stack the pink block on the red block",
            "(object_at_point purple_block tray) (is_free purple_block) (on pink_block red_block) "
            "(is_free pink_block)",
        ),
        (
            "stack the red, yellow and pink blocks on top of each other on the tray, red at the "
            "bottom",
            "(object_at_point red_block tray) (on yellow_block red_block) (on pink_block "
            "yellow_block) (is_free pink_block)",
        ),
    ],
)
def test_piles_side_by_side_on_one_point(text, expected):
    assert read("blocks", text) == goal(expected)


@pytest.mark.parametrize(
    "text",
    [
        "the red block should be on the purple block",
        "I'd like the red block on top of the purple one",
        "make sure the red block ends up atop the purple block",
        "put the purple block under the red block",
        "the purple block goes underneath the red block",
        "set the red block down on the purple block",
    ],
)
def test_wishes_passives_and_relations_read_as_on(text):
    assert read("blocks", text) == goal("(on red_block purple_block) (is_free red_block)")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("put the red block next to the yellow block", "could not place: 'next to'"),
        ("don't touch the red block, put the yellow block on the tray", "could not place: 'don't'"),
        ("stack the red block on the pink block unless it is there", "could not place: 'unless'"),
    ],
)
def test_beside_a_thing_negations_and_conditions_are_refused(text, message):
    with pytest.raises(TranslationError, match=message) as caught:
        read("blocks", text)
    assert "\n" not in str(caught.value)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "the purple block goes on the tray, the yellow block on the purple block, and the "
            "red block on top of that",
            "(object_at_point purple_block tray) (on yellow_block purple_block) "
            "(on red_block yellow_block) (is_free red_block)",
        ),
        (
            "put red on the tray. Then, separately on the tray, put pink with purple on top of it",
            "(object_at_point red_block tray) (is_free red_block) "
            "(object_at_point pink_block tray) (on purple_block pink_block) (is_free purple_block)",
        ),
        (
            "two stacks on the tray: one is red with yellow on it, the other is pink, purple going "
            "up",
            "(object_at_point red_block tray) (on yellow_block red_block) (is_free yellow_block) "
            "(object_at_point pink_block tray) (on purple_block pink_block) (is_free purple_block)",
        ),
    ],
)
def test_on_top_of_that_separately_and_going_up(text, expected):
    assert read("blocks", text) == goal(expected)


def test_a_number_must_fit_the_things_it_counts():
    assert read("water", "put the two cups on the brown box") == goal(
        "(object_at_point blue_cup store_point) (is_free blue_cup) "
        "(object_at_point yellow_cup store_point) (is_free yellow_cup)"
    )
    with pytest.raises(TranslationError, match="the scene has 4 that fit .*; say which 2"):
        read("blocks", "put two blocks on the tray")
    with pytest.raises(TranslationError, match="say which 3"):
        read("blocks", "lift three blocks")


def test_after_a_pour_it_is_the_cup_the_next_verb_fits():
    stored = "(object_at_point blue_cup store_point) (is_free blue_cup)"
    assert read("water", "take the blue cup, pour it into the yellow cup and put it away") == goal(
        f"(has_water yellow_cup) {stored}"
    )
    assert read("water", "pour the blue cup into the yellow one, then put it on the box") == goal(
        f"(has_water yellow_cup) {stored}"
    )
    assert read("water", "fill the yellow cup from the blue cup and hand it to me") == goal(
        "(has_water yellow_cup) (object_at_point yellow_cup serve_point)"
    )


def test_the_other_side_and_bare_directions_are_areas():
    assert read("blocks", "move the purple block to the other side of the table") == goal(
        "(object_at_area purple_block left_area) (is_free purple_block)"
    )
    assert read("blocks", "move the pink block left") == goal(
        "(object_at_area pink_block left_area) (is_free pink_block)"
    )
    assert read("fruit", "push the bowl leftwards") == goal("(object_at_area bowl left_area)")
    with pytest.raises(TranslationError, match="say which side"):
        read("blocks", "move the pink block to the other side")


def test_two_points_for_a_group_is_refused():
    with pytest.raises(TranslationError, match="could not tell which thing goes on"):
        read("mats", "put the two cups on the right on the cork mat and the wooden board")


def test_all_the_blocks_each_by_itself():
    assert read("blocks", "put all four blocks on the tray, each one by itself") == goal(
        " ".join(
            f"(object_at_point {c}_block tray) (is_free {c}_block)"
            for c in ("red", "yellow", "pink", "purple")
        )
    )
