"""The reader's vocabulary: the words it knows, grouped by what they do in a sentence."""

from __future__ import annotations


def _set(words: str) -> frozenset[str]:
    return frozenset(words.split())


COLOURS = _set(
    "red yellow purple black green blue orange white pink brown grey gray cyan magenta violet "
    "gold golden silver beige navy teal maroon lime indigo crimson turquoise"
)
DETERMINERS = _set(
    "the a an this that these those its their my your his her our some any each every all both "
    "either selected chosen given"
)
# Words that may stand before a noun without saying which thing it is.
MODIFIERS = _set(
    "small big large little tiny tall short round square heavy light wooden toy plastic metal "
    "ceramic coloured colored different empty full filled new old same remaining following "
    "single lone only first second third last next final top bottom middle lowest highest upper "
    "lower nice clean two three four five six seven eight nine ten of water"
)
NUMBER_WORDS = _set("one two three four five six seven eight nine ten")

# Nouns for the kinds of scene objects; an object is also called by its own name ("apple").
KIND_NOUNS = {
    "cup": _set("cup mug glass"),
    "block": _set("block cube brick"),
    "bowl": _set("bowl dish"),
    "fruit": _set("fruit"),
}
GENERIC_NOUNS = _set("object thing item")
# Things a table may hold but a scene may lack: named, so the error can say what it has instead.
THING_NOUNS = _set(
    "apple banana orange pear peach lemon plum kiwi mango cherry grape strawberry tomato "
    "fork spoon knife bottle can ball book pen phone sponge towel toy jar vase cup mug glass "
    "block cube brick bowl dish fruit"
)
MASS_NOUNS = _set("fruit")  # "the fruit" is all of it
POINT_NOUNS = _set(
    "point box tray mat shelf spot place plate coaster stand board position location centre "
    "center corner origin storage station"
)
POINT_KIND_WORDS = {
    "store": _set("store storage"),
    "serve": _set("serve serving"),
    "handover": _set("handover"),
    "tray": _set("tray"),
    "hand_origin": _set("resting rest origin"),
}
PERSON_WORDS = _set(
    "human person user guest customer someone somebody man woman lady gentleman visitor client "
    "me us him her"
)
WATER_WORDS = _set("water drink")
PRONOUNS = {"it": False, "them": True, "they": True}  # word -> plural
AREA_WORDS = {
    "left": "left_area",
    "right": "right_area",
    "middle": "overlap_area",
    "centre": "overlap_area",
    "center": "overlap_area",
    "overlap": "overlap_area",
}
SIDE_WORDS = _set("area side half part zone region section")
HAND_WORDS = {"left": ("left",), "right": ("right",), "both": ("left", "right")}

# Verbs, by the skill they ask for.  The destination decides what a "put" means.
POUR_VERBS = _set("pour pours pouring poured tip tipping empty emptying decant decanting")
FILL_VERBS = _set("fill fills filling filled refill")
SERVE_VERBS = _set(
    "serve serves serving served give gives giving hand hands handing deliver delivers "
    "delivering pass passing offer offering present"
)
MOVE_VERBS = _set(
    "put puts putting place places placing set sets setting lay laying leave leaving drop "
    "dropping move moves moving bring brings bringing take takes taking carry carries carrying "
    "get transfer transferring go goes going is are be sits sit stands stand ends end rest "
    "rests position load loading deposit stay stays lies lie"
)
STORE_VERBS = _set("store stores storing stored stow return returns returning tidy")
PUSH_VERBS = _set("push pushes pushing pushed slide slides sliding slid shove nudge drag shift")
LIFT_VERBS = _set("lift lifts lifting hold holds holding raise raising grab grasp pick keep")
WANT_VERBS = _set("want wants like needs need wish")
STACK_VERBS = _set("stack stacks stacking pile piling build building make making form create")
VERBS = (
    POUR_VERBS | FILL_VERBS | SERVE_VERBS | MOVE_VERBS | STORE_VERBS | PUSH_VERBS | LIFT_VERBS
    | WANT_VERBS | STACK_VERBS
)
# Verbs under which blocks named alone make a tower description.
TOWER_VERBS = STACK_VERBS | _set(
    "put place set lay go goes is are be sits sit stands stand start finish top arrange end "
    "ends stay stays lies lie"
)

DESTINATION_PREPS = _set("to into in inside onto on at toward towards upon atop over")
SOURCE_PREPS = _set("from off out")
WITH_PREPS = _set("with using")
BACK_WORDS = _set("back away")
CLAUSE_BREAKS = _set(", : and then after afterwards before once while next finally also plus")
SENTENCE_ENDS = _set(". ; ! ?")
PILE_NOUNS = _set("pile piles tower towers stack stacks column columns")
FILLER = _set(
    "please could can would will you i we let lets kindly just now first then up down out "
    "over there here also too so that which as for of s d ll re t ve make sure should must "
    "want wants like okay ok hey robot yes thanks thank the a an ready really carefully gently "
    "quickly slowly when done all both with by using right in front"
)
