"""JSON schemas of the MCAP channels neurocb writes (docs/architecture.md, "MCAP logs").

Foxglove-compatible messages (``foxglove.PoseInFrame``, ``foxglove.CompressedImage``) carry the
fields and required sets of Foxglove's published JSON schemas (foxglove-sdk
``schemas/jsonschema``), so Foxglove's 3D and Image panels recognise them; the optional
``message_id``/``lineage`` fields are left out. The ``neurocb.*`` schemas describe our own
messages. All times are simulated time.
"""

from __future__ import annotations

from typing import Any

POSE_IN_FRAME = "foxglove.PoseInFrame"
COMPRESSED_IMAGE = "foxglove.CompressedImage"
SPIKE_BATCH = "neurocb.SpikeBatch"
POPULATION_RATE = "neurocb.PopulationRate"
POPULATION_RATE_SERIES = "neurocb.PopulationRateSeries"
JOINT_STATE = "neurocb.JointState"
EVENT = "neurocb.Event"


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
        "Firing rates of one population over the window ending at the log time",
        {
            "rate_hz": _array({"type": ["number", "null"]}, "Rate of each neuron in Hz"),
            "mean_hz": {"type": ["number", "null"], "description": "Population mean in Hz"},
        },
        ["rate_hz", "mean_hz"],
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
        ["t0", "window", "t_end", "t", "mean_hz", "assemblies"],
    ),
    JOINT_STATE: _object(
        JOINT_STATE,
        "Arm joint state, modelled on sensor_msgs/JointState",
        {
            "timestamp": _time("Simulated time of the state"),
            "name": _array({"type": "string"}, "Joint names"),
            "position": _array({"type": ["number", "null"]}, "Joint angle in rad"),
            "velocity": _array({"type": ["number", "null"]}, "Joint velocity in rad/s"),
        },
        ["timestamp", "name", "position", "velocity"],
    ),
    EVENT: {
        "title": EVENT,
        "description": "Free-form protocol event (e.g. a phase change)",
        "type": "object",
    },
}
