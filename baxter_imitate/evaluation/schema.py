"""The documented schema of ``eval_info.json``, the result file of ``baxter-imitate eval``.

:data:`EVAL_INFO_SCHEMA` is a JSON Schema (draft 2020-12) whose ``description`` fields are
the documentation of every key; ``python -m baxter_imitate.evaluation.schema`` prints it,
for validating result files with any JSON Schema tool (for example
``jsonschema.validate(json.load(f), EVAL_INFO_SCHEMA)``). A test holds a real evaluation's
file to it, so the schema and the runner cannot drift apart: a key added to the result
is added here, with its description.
"""

from __future__ import annotations

import json

from baxter_imitate.evaluation.action_help import HOLD_WRIST_MODES
from baxter_imitate.evaluation.protocol import PERSON_KEY, SPLITS
from baxter_imitate.tasks.registry import TASKS, task_info

_NUMBER = {"type": "number"}
_RATE = {
    "type": "object",
    "description": "one success flag over the episodes",
    "properties": {
        "count": {"type": "integer", "minimum": 0, "description": "episodes with the flag"},
        "rate": {"type": "number", "minimum": 0, "maximum": 1, "description": "count / episodes"},
        "wilson95": {
            "type": "array",
            "items": {"type": "number", "minimum": 0, "maximum": 1},
            "minItems": 2,
            "maxItems": 2,
            "description": "the rate's Wilson score 95% interval [low, high]",
        },
    },
    "required": ["count", "rate", "wilson95"],
    "additionalProperties": False,
}
_FLAG_DOCS = {  # every task's latched flags (baxter_imitate.tasks.success's flags classes)
    "reached": "the held object came within 5 cm over the target (latched)",
    "poured": "pour: the cup tilted past 90 degrees over the target cup (latched)",
    "dropped": "place, drop: the released object came to rest inside the box (latched)",
    "grasped": "pick, rotate: the object was in the hand off the table (latched)",
    "lifted": "pick: the object's underside was 10 cm above the table in the hand (latched)",
    "stacked": "stack: the released object rested on the standing target's top (latched)",
    "moved": "push, pull, push_two_hands: the object moved 2 cm (latched)",
    "at_goal": "push, pull, push_two_hands: the released object rested within 5 cm of the "
    "mark (latched)",
    "turned": "rotate: set down turned 45 degrees or more; close_book: the cover went past "
    "upright (latched)",
    "pressed": "press: the button's cap went 8 mm down (latched)",
    "closed": "close_book: the cover rested within 10 degrees of closed (latched)",
    "is_success": "the task's success flag (baxter_imitate.tasks.registry: poured, dropped, "
    "lifted, stacked, at_goal, turned, pressed or closed)",
}
_MEASURE_DOCS = {  # baxter_imitate.tasks.success's continuous measures
    "closest_m": "the least horizontal distance to the target while above its rim",
    "tilt_offset_m": "pour: the mouth's distance from the target's axis when it first tilted "
    "past 90 degrees",
    "release_offset_m": "place: the object's distance from the box centre when it was let go",
    "lift_m": "pick: the highest the object's underside was above the table in the hand",
    "release_height_m": "drop: the underside's height above the rim at the last step in hand",
    "turn_deg": "rotate: the largest turn about the vertical, degrees",
    "depth_m": "press: the deepest the cap went below its rest",
    "angle_deg": "close_book: the least the cover was open, degrees (a hair below 0 closed)",
    "reach_m": "pick, rotate, press, close_book: the least distance from the acting hand to "
    "the object (a place object's centre, the cap's top, the cover's centre)",
}

EVAL_INFO_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "baxter-imitate eval_info.json",
    "description": "One evaluation of a policy on one group of the protocol's episodes (a "
    "task, object set, person set and split) (baxter_imitate.evaluation.runner.evaluate).",
    "type": "object",
    "properties": {
        "settings": {
            "type": "object",
            "description": "what was asked (settings.json holds the same; a rerun into the "
            "same folder must ask for the same)",
            "properties": {
                "policy": {"type": "string", "description": "the --policy name"},
                "task": {"enum": list(TASKS)},
                "object_set": {"enum": ["train", "novel"]},
                "episodes": {
                    "type": "integer",
                    "minimum": 1,
                    "description": "the first N protocol seeds",
                },
                "checkpoints": {"type": "array", "items": {"type": "string"}},
                "options": {"type": "object", "description": "the --policy-arg options"},
                "env_version": {
                    "type": ["integer", "null"],
                    "description": "the -v<N> asked for (null: the newest, see env_id)",
                },
                "image_size": {"type": "integer", "minimum": 16},
                "protocol_version": {"type": "integer", "minimum": 0},
                "split": {
                    "enum": list(SPLITS),
                    "description": "the protocol group: val (choices are made here) or test "
                    "(only reported)",
                },
                "person_set": {
                    "enum": list(PERSON_KEY),
                    "description": "the demonstrator's appearance set",
                },
                "hold_wrist": {
                    "enum": list(HOLD_WRIST_MODES),
                    "description": "action help: the wrist hold "
                    "(baxter_imitate.evaluation.action_help)",
                },
                "command_lead": {
                    "type": ["number", "null"],
                    "exclusiveMinimum": 0,
                    "description": "action help: env steps' share of the way commanded each "
                    "step (null: the targets as they are)",
                },
                "env_id": {"type": "string", "description": "the Gymnasium id run"},
            },
            "required": [
                "policy",
                "task",
                "object_set",
                "episodes",
                "checkpoints",
                "options",
                "env_version",
                "image_size",
                "protocol_version",
                "split",
                "person_set",
                "hold_wrist",
                "command_lead",
                "env_id",
            ],
            "additionalProperties": False,
        },
        "protocol_version": {
            "type": "integer",
            "minimum": 0,
            "description": "the evaluation protocol whose seeds were run",
        },
        "split": {"enum": list(SPLITS), "description": "the protocol group run"},
        "action_help": {
            "type": "string",
            "description": "the help the policy's targets got, as a table row names it "
            "('none', or e.g. 'lead 2.5 + wrist approach')",
        },
        "versions": {
            "type": "object",
            "description": "the versions that produced the result",
            "properties": {k: {"type": "string"} for k in ("baxter_imitate", "mujoco", "torch")},
            "required": ["baxter_imitate", "mujoco", "torch"],
            "additionalProperties": False,
        },
        "checkpoints": {
            "type": "array",
            "description": "each checkpoint file and the sha256 of its bytes",
            "items": {
                "type": "object",
                "properties": {
                    "path": {"type": "string"},
                    "sha256": {"type": "string", "pattern": "^[0-9a-f]{64}$"},
                    "trained_on": {
                        "type": ["string", "null"],
                        "description": "the task(s) the model was trained on, '+'-joined "
                        "(pour+place); null where the file records none",
                    },
                },
                "required": ["path", "sha256", "trained_on"],
                "additionalProperties": False,
            },
        },
        "unseen_task": {
            "type": ["boolean", "null"],
            "description": "true when the task scored is not among the tasks of every "
            "checkpoint that records its training data (task transfer); null when none does",
        },
        "aggregate": {
            "type": "object",
            "description": "over every finished episode",
            "properties": {
                "episodes": {"type": "integer", "minimum": 0},
                **{flag: {**_RATE, "description": doc} for flag, doc in _FLAG_DOCS.items()},
                "mean_beads_in_target": {
                    "type": ["number", "null"],
                    "description": "pour: mean fraction of beads in the target cup (null "
                    "for place)",
                },
                "mean_steps": _NUMBER,
                "measures": {
                    "type": "object",
                    "description": "each continuous measure of the task: its median over the "
                    "episodes that measured it (null: none did) and how many did",
                    "additionalProperties": {
                        "type": "object",
                        "properties": {
                            "median": {"type": ["number", "null"]},  # angles may be < 0
                            "measured": {"type": "integer", "minimum": 0},
                        },
                        "required": ["median", "measured"],
                        "additionalProperties": False,
                    },
                },
            },
            "required": [
                "episodes",
                "is_success",
                "mean_beads_in_target",
                "mean_steps",
                "measures",
            ],
            "additionalProperties": False,
        },
        "episodes": {
            "type": "array",
            "description": "one record per episode, sorted by index (episodes.jsonl holds "
            "the same records in the order they finished)",
            "items": {
                "type": "object",
                "properties": {
                    "index": {
                        "type": "integer",
                        "minimum": 0,
                        "description": "position in the protocol's seed list",
                    },
                    "seed": {"type": "integer", "minimum": 0, "description": "env.reset(seed=)"},
                    "task_config": {
                        "type": "string",
                        "description": "the episode's TaskConfig.to_json() (replays it exactly)",
                    },
                    "flags": {
                        "type": "object",
                        "description": "the success flags at the episode's end",
                        "properties": {flag: {"type": "boolean"} for flag in _FLAG_DOCS},
                        "required": ["is_success"],
                        "additionalProperties": False,
                    },
                    "beads_in_target": {"type": ["number", "null"], "minimum": 0, "maximum": 1},
                    "measures": {
                        "type": "object",
                        "description": "the success module's continuous measures at the "
                        "episode's end, metres (null: not measured; absent in records written "
                        "before the measures existed)",
                        "properties": {
                            name: {"type": ["number", "null"], "description": doc}
                            | ({} if name.endswith("_deg") else {"minimum": 0})
                            for name, doc in _MEASURE_DOCS.items()
                        },
                        "additionalProperties": False,
                    },
                    "steps": {"type": "integer", "minimum": 0},
                    "wall_s": {"type": "number", "minimum": 0, "description": "seconds"},
                    "video": {
                        "type": ["string", "null"],
                        "description": "its MP4's file name under videos/ (null: none)",
                    },
                },
                "required": [
                    "index",
                    "seed",
                    "task_config",
                    "flags",
                    "beads_in_target",
                    "steps",
                    "wall_s",
                    "video",
                ],
                "additionalProperties": False,
            },
        },
        "wall_s_this_run": {
            "type": "number",
            "minimum": 0,
            "description": "seconds this invocation ran (a resumed run counts only its part)",
        },
    },
    "required": [
        "settings",
        "protocol_version",
        "split",
        "action_help",
        "versions",
        "checkpoints",
        "unseen_task",
        "aggregate",
        "episodes",
        "wall_s_this_run",
    ],
    "additionalProperties": False,
    # the task's own flags: pour results carry "reached" and "poured", pick "grasped" and
    # "lifted" ... (baxter_imitate.tasks.registry)
    "allOf": [
        {
            "if": {"properties": {"settings": {"properties": {"task": {"const": task}}}}},
            "then": {
                "properties": {
                    "aggregate": {"required": list(task_info(task).flags)},
                    "episodes": {
                        "items": {
                            "properties": {"flags": {"required": list(task_info(task).flags)}}
                        }
                    },
                }
            },
        }
        for task in TASKS
    ],
}


if __name__ == "__main__":
    print(json.dumps(EVAL_INFO_SCHEMA, indent=1))
