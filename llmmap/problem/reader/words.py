"""The reader's vocabulary: the words it knows, grouped by what they do in a sentence."""

from __future__ import annotations


def word_set(words: str) -> frozenset[str]:
    return frozenset(words.split())


COLOURS = word_set(
    "red yellow purple black green blue orange white pink brown grey gray cyan magenta violet "
    "gold golden silver beige navy teal maroon lime indigo crimson turquoise"
)
DETERMINERS = word_set(
    "the a an this that these those its their my your his her our some any each every all both "
    "either selected chosen given"
)
# Words that may stand before a noun without saying which thing it is.
MODIFIERS = word_set(
    "small big large little tiny tall short round square heavy light wooden toy plastic metal "
    "ceramic coloured colored different empty full filled new old same remaining following "
    "single lone only first second third last next final top bottom middle lowest highest upper "
    "lower nice clean two three four five six seven eight nine ten of water"
)
NUMBER_WORDS = word_set("one two three four five six seven eight nine ten")

# Nouns for the kinds of scene objects; an object is also called by its own name ("apple").
KIND_NOUNS = {
    "cup": word_set("cup mug glass"),
    "block": word_set("block cube brick"),
    "bowl": word_set("bowl dish"),
    "fruit": word_set("fruit"),
}
GENERIC_NOUNS = word_set("object thing item")
# Things a table may hold but a scene may lack: named, so the error can say what it has instead.
THING_NOUNS = word_set(
    "apple banana orange pear peach lemon plum kiwi mango cherry grape strawberry tomato "
    "fork spoon knife bottle ball book pen phone sponge towel toy jar vase cup mug glass "
    "block cube brick bowl dish fruit"
)
MASS_NOUNS = word_set("fruit")  # "the fruit" is all of it
POINT_NOUNS = word_set(
    "point box tray mat shelf spot place plate coaster stand board position location centre "
    "center corner origin storage station"
)
POINT_KIND_WORDS = {
    "store": word_set("store storage"),
    "serve": word_set("serve serving"),
    "handover": word_set("handover"),
    "tray": word_set("tray"),
    "hand_origin": word_set("resting rest origin"),
}
PERSON_WORDS = word_set(
    "human person user guest customer someone somebody man woman lady gentleman visitor client "
    "guy people folks friend sir madam operator owner whoever anyone anybody me us him her"
)
WATER_WORDS = word_set("water drink")
PRONOUNS = {"it": False, "them": True, "they": True}  # word -> plural
AREA_WORDS = {
    "left": "left_area",
    "right": "right_area",
    "middle": "overlap_area",
    "centre": "overlap_area",
    "center": "overlap_area",
    "overlap": "overlap_area",
}
SIDE_WORDS = word_set("area side half part zone region section")
DIRECTION_WORDS = word_set("leftwards leftward rightwards rightward")
HAND_WORDS = {"left": ("left",), "right": ("right",), "both": ("left", "right")}

# Verbs, by the skill they ask for.  The destination decides what a "put" means.
POUR_VERBS = word_set("pour pours pouring poured tip tipping empty emptying decant decanting")
FILL_VERBS = word_set("fill fills filling filled refill")
SERVE_VERBS = word_set(
    "serve serves serving served give gives giving hand hands handing deliver delivers "
    "delivering pass passing offer offering present"
)
MOVE_VERBS = word_set(
    "put puts putting place places placing set sets setting lay laying leave leaving drop "
    "dropping move moves moving bring brings bringing take takes taking carry carries carrying "
    "get fetch transfer transferring shift go goes going is are be sits sit stands stand ends end "
    "rest rests position load loading deposit stay stays lies lie belong belongs add"
)
BRING_VERBS = word_set("bring brings bringing fetch carry carries carrying")
STORE_VERBS = word_set("store stores storing stored stow return returns returning tidy")
PUSH_VERBS = word_set("push pushes pushing pushed slide slides sliding slid shove nudge drag")
LIFT_VERBS = word_set("lift lifts lifting hold holds holding raise raising grab grasp pick keep")
# Holding is an end state: "hold the cup for me" says who asks, not who receives.
HOLD_VERBS = word_set("lift lifts lifting hold holds holding raise raising keep")
# Grasping for the person hands the thing over: "grab me the cup", "pick up the cup for me".
GRASP_VERBS = word_set("grab grabs grasp pick picks take takes get gets fetch")
WANT_VERBS = word_set("want wants like needs need wish has have contains contain")
# "the yellow cup has water (in it)": the water is in the thing named before
HAVE_WORDS = word_set("has have contains containing needs need wants")
STACK_VERBS = word_set("stack stacks stacking pile piling build building make making form create")
VERBS = (
    POUR_VERBS
    | FILL_VERBS
    | SERVE_VERBS
    | MOVE_VERBS
    | STORE_VERBS
    | PUSH_VERBS
    | LIFT_VERBS
    | WANT_VERBS
    | STACK_VERBS
)
# Verbs under which blocks named alone make a tower description.
TOWER_VERBS = (
    STACK_VERBS
    | WANT_VERBS
    | word_set(
        "put place set lay go goes is are be sits sit stands stand start finish top arrange end "
        "ends stay stays lies lie add"
    )
)

DESTINATION_PREPS = word_set("to into in inside onto on at toward towards upon atop over")
SOURCE_PREPS = word_set("from off out")
WITH_PREPS = word_set("with using")
ROLE_PREPS = DESTINATION_PREPS | SOURCE_PREPS | WITH_PREPS | word_set("for of front")
BACK_WORDS = word_set("back away")
CLAUSE_BREAKS = word_set(
    ", : and then after afterwards before once while next finally also plus followed"
)
SENTENCE_ENDS = word_set(". ; ! ?")
PILE_NOUNS = word_set("pile piles tower towers stack stacks column columns")
FILLER = word_set(
    "please could can would will you i we let lets kindly just now first then up down out "
    "over there here also too so that which as for of s d ll re t ve make sure should must "
    "want wants like okay ok hey robot yes thanks thank the a an ready really carefully gently "
    "quickly slowly when done all both with by using right in front well time air together "
    "simultaneously same order sequence"
)
