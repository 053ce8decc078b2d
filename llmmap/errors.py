"""The one error family of llmmap: the library raises, the CLI turns it into one line."""


class LlmmapError(Exception):
    """An error meant to be shown to the user as it is."""

    exit_code = 2


class InputError(LlmmapError):
    """Bad input from the user: a missing file, malformed JSON, an unknown name."""


class PddlError(LlmmapError):
    """PDDL text that does not parse or does not fit the domain."""


class SceneError(InputError):
    """A scene that is malformed or refers to something it does not contain."""


class TranslationError(LlmmapError):
    """An instruction that could not be turned into a goal."""

    exit_code = 1


class PlanningError(LlmmapError):
    """A planner that failed: unsolvable, out of time, crashed or missing."""

    exit_code = 1


class ExecutionError(LlmmapError):
    """A plan that the executor rejected."""

    exit_code = 1


class Unsolvable(PlanningError):
    """The planner proved that no plan reaches the goal."""

    exit_code = 3


class PlannerTimeout(PlanningError):
    """The planner did not finish before its deadline."""

    exit_code = 4


class PlannerCrashed(PlanningError):
    """The planner stopped with an error of its own."""

    exit_code = 5


class PlannerMissing(PlanningError):
    """The planner, or what it needs to run (Java, an extra package), is not installed."""

    exit_code = 6


class SimulatorMissing(LlmmapError):
    """The physics simulator or the arm model it loads is not installed."""

    exit_code = 6
