"""JSON Schema of optigrip's result format (``optigrip schema --result``), format version 2.

Core fields are strict; families add their own documented extras at the top level (``H``, ``R_fc``,
``ranking``, ``worst_direction``, ...; ``robustness`` is typed below), and fingers and checks carry family-specific details, so those
objects allow further properties.
"""
from __future__ import annotations

from optigrip.models.result import FORMAT_VERSION, Status

_NUM = {"type": ["number", "null"]}
_INT = {"type": ["integer", "null"]}
_PAIR = {"anyOf": [{"type": "null"}, {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}]}

_FINGER = {
    "type": "object",
    "required": ["edge", "vertex", "at", "point", "direction", "torque", "force"],
    "properties": {"edge": _INT, "vertex": _INT, "at": _NUM, "point": _PAIR, "direction": _PAIR, "torque": _NUM,
                   "force": _NUM, "angle": _NUM},
}

_CHECK = {
    "type": "object",
    "required": ["method", "value", "agrees"],
    "properties": {"method": {"type": "string"}, "value": _NUM, "agrees": {"type": "boolean"},
                   "lower": _NUM, "upper": _NUM},  # the certified bracket, when the check proves one
}

_SOLVER = {
    "type": "object",
    "required": ["name", "status", "iterations", "seconds", "solves"],
    "properties": {"name": {"type": "string"}, "status": {"type": "string"}, "iterations": _INT,
                   "seconds": {"type": "number", "minimum": 0}, "solves": {"type": "integer", "minimum": 0}},
}

_SEARCH = {
    "type": "object",
    "required": ["candidates", "pruned_by_bound", "solved", "failed"],
    "properties": {"candidates": {"type": "integer"}, "pruned_by_bound": {"type": "integer"},
                   "solved": {"type": "integer"}, "failed": {"type": "integer"}, "seconds": {"type": "number"},
                   "bound_gap": _NUM, "exhaustive": {"type": "boolean"},
                   "failed_candidates": {"type": "array", "items": {"type": "string"}}},
}

_EXPECT = {
    "type": "object",
    "required": ["value", "tolerance", "status", "met", "reason"],
    "properties": {"value": _NUM, "tolerance": {"type": "number"}, "status": {"type": ["string", "null"]},
                   "met": {"type": "boolean"}, "reason": {"type": "string"}},
    "additionalProperties": False,
}

_ROBUSTNESS = {  # docs/theory.md §5: the worst case under placement error (models/robustness.py)
    "type": "object",
    "required": ["tolerance", "worst_case", "worst_corner", "relative_loss"],
    "properties": {"tolerance": {"type": "number", "minimum": 0}, "quality": {"type": "string"},
                   "sense": {"enum": ["min", "max"]}, "nominal": _NUM, "worst_case": _NUM,
                   "worst_corner": {"type": "object", "required": ["side", "at", "points"],
                                    "properties": {"side": {"enum": ["low", "high"]},
                                                   "at": {"type": "array", "items": {"type": "number"}},
                                                   "points": {"type": "array", "items": _PAIR}}},
                   "other_corner": _NUM, "relative_loss": {"type": "number", "minimum": 0, "maximum": 1},
                   "intervals": {"type": "array", "items": {
                       "type": "object", "required": ["edge", "from", "to"],
                       "properties": {"edge": {"type": "integer"}, "from": {"type": "number"},
                                      "to": {"type": "number"}, "points": {"type": "array", "items": _PAIR}}}},
                   "check": _CHECK},
}

_UNIT = {"type": ["string", "null"]}
_UNITS = {  # the units of the result's numbers (None: the input's own, unnamed unit)
    "type": "object",
    "required": ["length", "force", "torque"],
    "properties": {"length": _UNIT, "force": _UNIT, "torque": _UNIT},
    "additionalProperties": False,
}

_RESULT = {
    "type": "object",
    "required": ["optigrip_version", "format_version", "name", "problem", "status", "objective", "fingers",
                 "check", "solver"],
    "properties": {
        "optigrip_version": {"type": "string"},
        "format_version": {"const": FORMAT_VERSION},
        "name": {"type": "string"},
        "problem": {"type": "string"},
        "status": {"enum": [s.value for s in Status]},
        "objective": {"type": "object", "required": ["name", "sense", "value"],
                      "properties": {"name": {"type": "string"}, "sense": {"enum": ["min", "max"]},
                                     "value": _NUM, "bound": _NUM},
                      "additionalProperties": False},
        "fingers": {"type": "array", "items": _FINGER},
        "check": _CHECK,
        "solver": _SOLVER,
        "search": _SEARCH,
        "robustness": _ROBUSTNESS,
        "expect": _EXPECT,
        "file": {"type": "string"},
        "error": {"type": "string"},
        "seconds": {"type": "number", "minimum": 0, "description": "wall time of the whole problem"},
        "units": _UNITS,
    },
}

#: An input error in a batch's JSON (``status: error``): the file, its name and the message.
_INPUT_ERROR = {
    "type": "object",
    "required": ["file", "name", "status", "error"],
    "properties": {"file": {"type": "string"}, "name": {"type": "string"}, "status": {"const": "error"},
                   "error": {"type": "string"}, "optigrip_version": {"type": "string"},
                   "format_version": {"const": FORMAT_VERSION}},
}


def result_schema() -> dict:
    """The JSON Schema of one result object (``solve --json`` prints an array of these or input errors)."""
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "optigrip result",
            "description": ("One problem's answer. Ranges unbounded on a side are {lower, upper} objects with "
                            "null for the missing side; unknown numbers are null."),
            "oneOf": [_RESULT, _INPUT_ERROR]}
