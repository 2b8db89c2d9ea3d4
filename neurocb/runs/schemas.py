"""JSON schemas of the MCAP channels neurocb writes (docs/architecture.md, "MCAP logs").

Foxglove's messages (``foxglove.PoseInFrame``, ``foxglove.CompressedImage``,
``foxglove.JointStates``, ``foxglove.FrameTransforms``, ``foxglove.SceneUpdate``) are described
here by the part of Foxglove's published JSON schemas (the ``@foxglove/schemas`` package) that
neurocb writes: the same names, types and required sets, so Foxglove's panels recognise them;
fields neurocb never writes are left out. tests/test_run_log.py validates every
``foxglove.*`` message of a real run against the official schemas themselves
(tests/data/foxglove_schemas/). The ``neurocb.*`` schemas describe our own messages. All times
are simulated time.
"""

from __future__ import annotations

from typing import Any

POSE_IN_FRAME = "foxglove.PoseInFrame"
COMPRESSED_IMAGE = "foxglove.CompressedImage"
SPIKE_BATCH = "neurocb.SpikeBatch"
POPULATION_RATE = "neurocb.PopulationRate"
POPULATION_RATE_SERIES = "neurocb.PopulationRateSeries"
JOINT_STATES = "foxglove.JointStates"
FRAME_TRANSFORMS = "foxglove.FrameTransforms"
SCENE_UPDATE = "foxglove.SceneUpdate"
EVENT = "neurocb.Event"
SEGMENT = "neurocb.Segment"


def _number(description: str) -> dict[str, Any]:
    return {"type": "number", "description": description}


def _time(description: str) -> dict[str, Any]:
    return {
        "type": "object",
        "title": "time",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
        },
        "description": description,
    }


def _object(title: str, description: str, properties: dict, required: list[str]) -> dict:
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
    }


def _array(items: dict[str, Any], description: str) -> dict[str, Any]:
    return {"type": "array", "items": items, "description": description}


_VECTOR3 = _object(
    "foxglove.Vector3",
    "Point denoting position in 3D space",
    {axis: _number(f"{axis} coordinate length") for axis in "xyz"},
    list("xyz"),
)
_QUATERNION = _object(
    "foxglove.Quaternion",
    "Quaternion denoting orientation in 3D space",
    {axis: _number(f"{axis} value") for axis in "xyzw"},
    list("xyzw"),
)
_POSE = _object(
    "foxglove.Pose",
    "Pose in 3D space",
    {"position": _VECTOR3, "orientation": _QUATERNION},
    ["position", "orientation"],
)
_COLOR = _object(
    "foxglove.Color",
    "A color in RGBA format",
    {c: {"type": "number", "minimum": 0, "maximum": 1, "description": f"{c} value between 0 and 1"}
     for c in ("r", "g", "b", "a")},
    ["r", "g", "b", "a"],
)
_POINT3 = _object(
    "foxglove.Point3",
    "A point representing a position in 3D space",
    {axis: _number(f"{axis} coordinate position") for axis in "xyz"},
    list("xyz"),
)
_SHAPE = {"pose": _POSE, "size": _VECTOR3, "color": _COLOR}
_DURATION = {
    "type": "object",
    "title": "duration",
    "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}},
    "description": "Length of time (relative to timestamp) after which the entity should be deleted; zero: never",
}
_PRIMITIVES = {
    "cubes": _object("foxglove.CubePrimitive", "A primitive representing a cube or rectangular prism",
                     _SHAPE, ["pose", "size", "color"]),
    "spheres": _object("foxglove.SpherePrimitive", "A primitive representing a sphere or ellipsoid",
                       _SHAPE, ["pose", "size", "color"]),
    "cylinders": _object(
        "foxglove.CylinderPrimitive", "A primitive representing a cylinder, elliptic cylinder, or truncated cone",
        {**_SHAPE, "bottom_scale": _number("0-1, ratio of the diameter of the cylinder's bottom face"),
         "top_scale": _number("0-1, ratio of the diameter of the cylinder's top face")},
        ["pose", "size", "bottom_scale", "top_scale", "color"]),
    "lines": _object(
        "foxglove.LinePrimitive", "A primitive representing a series of points connected by lines",
        {"type": {"type": "integer", "description": "Drawing primitive: 0 strip, 1 loop, 2 list"},
         "pose": _POSE, "thickness": _number("Width of the line"),
         "scale_invariant": {"type": "boolean", "description": "Whether thickness is in pixels, not m"},
         "points": _array(_POINT3, "Points along the line"), "color": _COLOR,
         "colors": _array(_COLOR, "Per-point colors (empty: use color)"),
         "indices": _array({"type": "integer", "minimum": 0}, "Indices into points (empty: in order)")},
        ["type", "pose", "thickness", "scale_invariant", "points", "color", "colors", "indices"]),
    "arrows": _array({"type": "object"}, "Arrow primitives (neurocb writes none)"),
    "triangles": _array({"type": "object"}, "Triangle list primitives (neurocb writes none)"),
    "texts": _array({"type": "object"}, "Text primitives (neurocb writes none)"),
    "models": _array({"type": "object"}, "Model primitives (neurocb writes none)"),
}
_SCENE_ENTITY = _object(
    "foxglove.SceneEntity",
    "A visual element in a 3D scene. An entity may be composed of multiple primitives which all share the same frame of reference.",
    {
        "timestamp": _time("Timestamp of the entity"),
        "frame_id": {"type": "string", "description": "Frame of reference"},
        "id": {"type": "string", "description": "Identifier for the entity"},
        "lifetime": _DURATION,
        "frame_locked": {"type": "boolean",
                         "description": "Whether the entity should keep its location in the fixed frame (false) or follow the frame specified in frame_id as it moves relative to the fixed frame (true)"},
        "metadata": _array({"type": "object", "properties": {"key": {"type": "string"}, "value": {"type": "string"}},
                            "required": ["key", "value"]}, "Additional user-provided metadata"),
        **{k: (v if v.get("type") == "array" else _array(v, v["description"])) for k, v in _PRIMITIVES.items()},
    },
    ["timestamp", "frame_id", "id", "lifetime", "frame_locked", "metadata", "arrows", "cubes", "spheres",
     "cylinders", "lines", "triangles", "texts", "models"],
)
_FRAME_TRANSFORM = _object(
    "foxglove.FrameTransform",
    "A transform between two reference frames in 3D space",
    {
        "timestamp": _time("Timestamp of transform"),
        "parent_frame_id": {"type": "string", "description": "Name of the parent frame"},
        "child_frame_id": {"type": "string", "description": "Name of the child frame"},
        "translation": _VECTOR3,
        "rotation": _QUATERNION,
    },
    ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"],
)
_JOINT_STATE = _object(
    "foxglove.JointState",
    "The state of a single joint (revolute or prismatic)",
    {
        "name": {"type": "string", "description": "Joint name"},
        "position": _number("Joint position. Radians for revolute joints"),
        "velocity": _number("Joint velocity. Rad/s for revolute joints"),
    },
    ["name"],
)

SCHEMAS: dict[str, dict[str, Any]] = {
    POSE_IN_FRAME: _object(
        POSE_IN_FRAME,
        "A timestamped pose for an object or reference frame in 3D space",
        {
            "timestamp": _time("Timestamp of pose"),
            "frame_id": {
                "type": "string",
                "description": "Frame of reference for pose position and orientation",
            },
            "pose": _POSE,
        },
        ["timestamp", "frame_id", "pose"],
    ),
    COMPRESSED_IMAGE: _object(
        COMPRESSED_IMAGE,
        "A compressed image",
        {
            "timestamp": _time("Timestamp of image"),
            "frame_id": {"type": "string", "description": "Frame of reference for the image"},
            "data": {
                "type": "string",
                "contentEncoding": "base64",
                "description": "Compressed image data",
            },
            "format": {"type": "string", "description": "Image format: jpeg, png, webp, avif"},
        },
        ["timestamp", "frame_id", "data", "format"],
    ),
    SPIKE_BATCH: _object(
        SPIKE_BATCH,
        "Spikes of one population in one window or batch: spike k is neuron[k] at t0 + step[k] * dt",
        {
            "t0": _number("Window start, simulated time in s"),
            "dt": _number("Simulation step in s"),
            "step0": {"type": "integer", "minimum": 0, "description": "Global step index of t0"},
            "neuron": _array({"type": "integer", "minimum": 0}, "Index of the spiking neuron"),
            "step": _array({"type": "integer", "minimum": 0}, "Step of the spike after t0"),
        },
        ["t0", "dt", "neuron", "step"],
    ),
    POPULATION_RATE: _object(
        POPULATION_RATE,
        "Firing rates of one population over the window [t0, t0 + window) that starts at the log time",
        {
            "t0": _number("Window start, simulated time in s (the log time)"),
            "window": _number("Window length in s"),
            "rate_hz": _array({"type": ["number", "null"]}, "Rate of each neuron in Hz"),
            "mean_hz": {"type": ["number", "null"], "description": "Population mean in Hz"},
        },
        ["t0", "window", "rate_hz", "mean_hz"],
    ),
    POPULATION_RATE_SERIES: _object(
        POPULATION_RATE_SERIES,
        "Mean firing rates of one population in consecutive windows of one batch (about 1 s, "
        "or up to the end of a reach), logged at the batch start. Window k spans [t[k], t[k+1]) "
        "(the last ends at t_end). In Foxglove's Plot panel use the 'Message path' x-axis: "
        "x .t[:], y .mean_hz[:] or .assemblies[:]{name==\"x+\"}.mean_hz[:]",
        {
            "t0": _number("Batch start, simulated time in s"),
            "window": _number("Rate window in s"),
            "t_end": _number("Batch end, simulated time in s"),
            "t": _array({"type": "number"}, "Start of each window, simulated time in s"),
            "length": _array({"type": "number"}, "Length of each window in s (the last may be shorter)"),
            "mean_hz": _array({"type": ["number", "null"]}, "Population mean rate in each window, Hz"),
            "assemblies": _array(
                {
                    "type": "object",
                    "properties": {
                        "name": {"type": "string", "description": "Assembly name"},
                        "mean_hz": _array({"type": ["number", "null"]},
                                          "Assembly mean rate in each window, Hz"),
                    },
                    "required": ["name", "mean_hz"],
                },
                "Named assemblies of the population, in config order (empty if none)",
            ),
            "rate_hz": _array({"type": ["number", "null"]},
                              "Rate of each neuron over the whole batch, Hz"),
        },
        ["t0", "window", "t_end", "t", "length", "mean_hz", "assemblies"],
    ),
    JOINT_STATES: _object(
        JOINT_STATES,
        "The state of a set of joints at a given time",
        {"timestamp": _time("Timestamp of the joint states"), "joints": _array(_JOINT_STATE, "Joint states")},
        ["timestamp", "joints"],
    ),
    FRAME_TRANSFORMS: _object(
        FRAME_TRANSFORMS,
        "An array of FrameTransform messages",
        {"transforms": _array(_FRAME_TRANSFORM, "Array of transforms")},
        ["transforms"],
    ),
    SCENE_UPDATE: _object(
        SCENE_UPDATE,
        "An update to the entities displayed in a 3D scene",
        {
            "deletions": _array(
                {"type": "object", "properties": {"timestamp": _time("Timestamp of the deletion"),
                                                  "type": {"type": "integer", "description": "0: matching id, 1: all"},
                                                  "id": {"type": "string"}},
                 "required": ["timestamp", "type", "id"]},
                "Scene entities to delete"),
            "entities": _array(_SCENE_ENTITY, "Scene entities to add or replace"),
        },
        ["deletions", "entities"],
    ),
    EVENT: {
        "title": EVENT,
        "description": "Free-form protocol event (e.g. a phase change)",
        "type": "object",
    },
    SEGMENT: {
        **_object(
            SEGMENT,
            "A segment of the protocol that ended (a reach, a babbling move): [start, stop) in simulated "
            "time, logged at its stop, with what the protocol records about it",
            {
                "kind": {"type": "string", "description": "What the segment is: reach, babble"},
                "start": _number("Segment start, simulated time in s"),
                "stop": _number("Segment stop, simulated time in s"),
            },
            ["kind", "start", "stop"],
        ),
        "additionalProperties": True,
    },
}
