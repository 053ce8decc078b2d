"""The LLM-direct baseline of the paper: the model writes the two-hand plan itself, as JSON.

Its answer becomes a ParallelPlan, or a clear error when it is not JSON, names an unknown
skill, or gives a skill wrong or unknown arguments.  Whether the plan works is left to the
executor (`llmmap validate`), exactly as for a planner's plan.  By default there is no
repair, as in the paper; `max_repairs` allows a bounded one for malformed answers only."""

from __future__ import annotations

import json
from collections.abc import Sequence
from itertools import combinations

from llmmap.domain import bimanual_domain, domain_text
from llmmap.errors import PddlError
from llmmap.llm import fences, grammar
from llmmap.llm.base import (
    ChatModel,
    ChatRequest,
    Completion,
    Constraint,
    ConstraintKind,
    Message,
    system,
    user,
)
from llmmap.llm.errors import LlmAnswerError
from llmmap.pddl.grounding import instantiate
from llmmap.pddl.model import Domain
from llmmap.plan.model import ParallelPlan, PlanAction, PlanStats
from llmmap.problem import prompts
from llmmap.problem.initial_state import scene_objects
from llmmap.problem.llm_writer import Describe, clip_error, default_describe
from llmmap.problem.repair import Attempt, Rejected, Stage, converse
from llmmap.scene.model import Frozen, Scene
from llmmap.scene.recognizer import recognize

MAX_STEPS = 40  # StackBlock-5 plans run to about 20 steps
DEFAULT_MAX_TOKENS = 4096


class DirectRun(Frozen):
    plan: ParallelPlan
    attempts: tuple[Attempt, ...]

    @property
    def llm_s(self) -> float:
        return sum(a.llm_s for a in self.attempts)


class LlmDirectPlanner:
    """Ask a chat model for the plan itself: scene and instruction in, JSON steps out."""

    def __init__(
        self,
        model: ChatModel,
        *,
        domain: Domain | None = None,
        describe: Describe = default_describe,
        max_tokens: int = DEFAULT_MAX_TOKENS,
        max_steps: int = MAX_STEPS,
        max_repairs: int = 0,
    ) -> None:
        self.model = model
        self.name = f"llm-direct:{model.name}"
        self.domain = domain or bimanual_domain()
        self.describe = describe
        self.max_tokens = max_tokens
        self.max_steps = max_steps
        self.max_repairs = max_repairs
        # The answer is JSON either way; only a schema can constrain it.
        self.constrained = ConstraintKind.JSON in model.constraints

    def plan(self, scene: Scene, instruction: str) -> DirectRun:
        """Return the model's plan; raise RepairFailed when no answer is a well-formed plan."""
        plan, attempts = converse(
            self.model,
            self.prompt(scene, instruction),
            lambda history, n: self.request(history, scene, n),
            lambda completion: (self.decode(completion, scene), 0.0),
            self.repair_message,
            self.max_repairs,
        )
        llm_s = sum(a.llm_s for a in attempts)
        stats = PlanStats(planner=self.name, planner_s=0.0, total_s=llm_s)
        return DirectRun(plan=plan.model_copy(update={"stats": stats}), attempts=attempts)

    def prompt(self, scene: Scene, instruction: str) -> tuple[Message, ...]:
        shown = [
            prompts.fill(
                "example.txt",
                number=number,
                scene=self.describe(example.scene, recognize(example.scene)).strip(),
                instruction=example.instruction,
                answer=json.dumps({"steps": example.plan}),
            )
            for number, example in enumerate(prompts.examples(scene), 1)
        ]
        task = prompts.fill(
            "direct_task.txt",
            knowledge=prompts.knowledge(scene),
            domain=domain_text().strip(),
            examples=prompts.examples_text(scene, shown),
            scene=self.describe(scene, recognize(scene)).strip(),
            instruction=instruction.strip(),
            format=self._format(),
        )
        return (system(prompts.system_text(scene)), user(task))

    def request(self, messages: Sequence[Message], scene: Scene, attempt: int) -> ChatRequest:
        constraint = None
        if self.constrained:
            schema = grammar.plan_schema(self.domain, self._objects(scene), self.max_steps)
            constraint = Constraint(kind=ConstraintKind.JSON, spec=grammar.schema_text(schema))
        return ChatRequest(
            messages=tuple(messages),
            constraint=constraint,
            max_tokens=self.max_tokens,
            attempt=attempt,
        )

    def repair_message(self, error: str) -> Message:
        return user(prompts.fill("repair.txt", error=clip_error(error), format=self._format()))

    def decode(self, completion: Completion, scene: Scene) -> ParallelPlan:
        """Return the plan the answer holds; raise Rejected saying what is malformed."""
        try:
            return self._decode(completion, scene)
        except LlmAnswerError as e:
            raise Rejected(Stage.ANSWER, e) from e
        except PddlError as e:
            raise Rejected(Stage.PDDL, e) from e

    def _decode(self, completion: Completion, scene: Scene) -> ParallelPlan:
        if completion.finish_reason == "length":
            raise LlmAnswerError(
                f"the answer was cut off at the {self.max_tokens}-token limit; write it shorter"
            )
        if not completion.text.strip():
            raise LlmAnswerError("the answer is empty")
        steps_json = grammar.json_items(fences.extract_json(completion.text), "steps")
        objects = self._objects(scene)
        schemas = {name: a.params for name, a in self.domain.actions.items()}
        pairs = list(combinations(scene.robot_cell.hand_names, 2))
        steps = []
        for t, step in enumerate(steps_json):
            actions = step if isinstance(step, list) else [step]  # a lone action is a step
            row = []
            for i, item in enumerate(actions):
                where = f"steps[{t}][{i}]"
                name, args = grammar.named_args(
                    self._with_the_pair(item, pairs), grammar.ACTION_KEY, schemas, where
                )
                try:
                    ground = instantiate(self.domain, objects, self.domain.actions[name], args)
                except PddlError as e:
                    raise PddlError(f"{where}: {e}") from None
                row.append(PlanAction(action=name, args=args, hands=ground.hands))
            steps.append(tuple(row))
        if not steps:
            raise LlmAnswerError("the plan has no steps")
        return ParallelPlan(makespan=len(steps), steps=tuple(steps))

    def _with_the_pair(self, item: object, pairs: list[tuple[str, str]]) -> object:
        """A joint skill in the old form, without its two hands (when the domain named them as
        constants), with the cell's one pair of hands put in; anything else as it is."""
        if len(pairs) != 1 or not isinstance(item, dict):
            return item
        schema = self.domain.actions.get(item.get(grammar.ACTION_KEY))
        if schema is None or len(schema.params) < 2:
            return item
        hands = schema.params[:2]
        if not all(self.domain.is_subtype(p.type, self.domain.agent_type) for p in hands):
            return item
        hand_keys = [grammar.param_key(p) for p in hands]
        args = item.get("args")
        if isinstance(args, list) and len(args) == len(schema.params) - 2:
            return {**item, "args": [*pairs[0], *args]}
        if not isinstance(args, list) and not any(k in item for k in hand_keys):
            return {**item, **dict(zip(hand_keys, pairs[0], strict=True))}
        return item

    def _objects(self, scene: Scene) -> dict[str, str]:
        return {**self.domain.constants, **scene_objects(scene)}

    def _format(self) -> str:
        return prompts.text("format_plan_json.txt").strip()
