"""Tests of the YAML loader: every user error is one issue at the right file, line and field."""

from __future__ import annotations

import pickle
import textwrap
from pathlib import Path
from typing import Annotated, Literal

import pytest
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from neurocb.config.load import (
    SET_FILE,
    ConfigError,
    ConfigIssue,
    config_hash,
    dump_yaml,
    load,
    locate_issues,
    read_yaml,
    validate_data,
)


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Population(Strict):
    n: int = Field(gt=0)
    neuron: Literal["izhikevich", "poisson"] = "izhikevich"


class Projection(Strict):
    pre: str
    post: str
    w_init: float = 0.0
    p: float = Field(1.0, ge=0, le=1)
    delay_ms: list[float] = [1.0]

    @field_validator("delay_ms")
    @classmethod
    def _at_least_one_step(cls, delays: list[float]) -> list[float]:
        if any(d < 1 for d in delays):
            raise ValueError("delays must be at least 1 ms (one SNN step)")
        return delays


class Reach(Strict):
    kind: Literal["reach"]
    n_targets: int = 8
    radius_m: float = 0.1


class Babble(Strict):
    kind: Literal["babble"]
    duration_s: float = 10.0


class Experiment(Strict):
    name: str
    seed: int = 0
    populations: dict[str, Population]
    projections: dict[str, Projection] = {}
    protocols: list[Annotated[Reach | Babble, Field(discriminator="kind")]] = []


EXPERIMENT = """\
name: radial
seed: 3
populations:
  GC: {n: 200}
  PC:
    n: 4
projections:
  GC_PC:
    pre: GC
    post: PC
    w_init: 0.5
protocols:
  - kind: babble
  - kind: reach
    n_targets: 8
"""


def write(directory: Path, name: str, text: str) -> Path:
    path = directory / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text))
    return path


def edited(old: str, new: str) -> str:
    assert old in EXPERIMENT
    return EXPERIMENT.replace(old, new)


def only_issue(call) -> ConfigIssue:
    with pytest.raises(ConfigError) as info:
        call()
    assert len(info.value.issues) == 1, str(info.value)
    return info.value.issues[0]


def test_valid_experiment_loads(tmp_path):
    exp = load(write(tmp_path, "exp.yaml", EXPERIMENT), Experiment)
    assert exp.projections["GC_PC"].w_init == 0.5
    assert [p.kind for p in exp.protocols] == ["babble", "reach"]


@pytest.mark.parametrize("old, new, line, field, message", [
    ("    w_init: 0.5", "    w_inti: 0.5", 11, "projections.GC_PC.w_inti",
     "unknown field, did you mean 'w_init'?"),
    ("w_init: 0.5", "w_init: abc", 11, "projections.GC_PC.w_init",
     "expected a number, got 'abc'"),
    ("w_init: 0.5", "p: 1.5", 11, "projections.GC_PC.p",
     "expected a value <= 1.0, got 1.5"),
    ("{n: 200}", "{n: -5}", 4, "populations.GC.n", "expected a value > 0, got -5"),
    ("    pre: GC\n", "", 8, "projections.GC_PC.pre", "field required"),
    ("w_init: 0.5", "delay_ms: [0.5]", 11, "projections.GC_PC.delay_ms",
     "delays must be at least 1 ms (one SNN step)"),
    ("{n: 200}", "{n: 200, neuron: lif}", 4, "populations.GC.neuron",
     "expected 'izhikevich' or 'poisson', got 'lif'"),
    ("    n_targets: 8", "    n_target: 8", 15, "protocols.1.n_target",
     "unknown field, did you mean 'n_targets'?"),
    ("  - kind: babble", "  - kind: dance", 13, "protocols.0.kind",
     "unknown variant 'dance', expected one of 'reach', 'babble'"),
    ("name: radial\n", "", 1, "name", "field required"),
])
def test_value_error_is_located(tmp_path, old, new, line, field, message):
    path = write(tmp_path, "exp.yaml", edited(old, new))
    assert only_issue(lambda: load(path, Experiment)) == (str(path), line, field, message)


def test_issue_formatting(tmp_path):
    path = write(tmp_path, "exp.yaml", edited("seed: 3", "seed: x"))
    with pytest.raises(ConfigError) as info:
        load(path, Experiment)
    assert str(info.value) == f"{path}:2: seed: expected an integer, got 'x'"
    assert str(ConfigIssue("a.yaml", None, "", "file not found")) == "a.yaml: file not found"


def test_several_errors_are_all_reported(tmp_path):
    text = edited("seed: 3", "seed: x").replace("{n: 200}", "{n: 0}")
    with pytest.raises(ConfigError) as info:
        load(write(tmp_path, "exp.yaml", text), Experiment)
    assert [(i.line, i.field) for i in info.value.issues] == [(2, "seed"), (4, "populations.GC.n")]


def test_error_inside_included_file_names_that_file(tmp_path):
    net = write(tmp_path, "network/pops.yaml", """\
        GC: {n: 200}
        PC:
          n: zero
        """)
    path = write(tmp_path, "exp.yaml", "name: radial\npopulations: !include network/pops.yaml\n")
    issue = only_issue(lambda: load(path, Experiment))
    assert issue == (str(net), 3, "populations.PC.n", "expected an integer, got 'zero'")


def test_nested_include_paths_are_relative_to_the_including_file(tmp_path):
    write(tmp_path, "net/gc.yaml", "n: 7\n")
    write(tmp_path, "net/pops.yaml", "GC: !include gc.yaml\n")
    path = write(tmp_path, "exp.yaml", "name: a\npopulations: !include net/pops.yaml\n")
    assert load(path, Experiment).populations["GC"].n == 7


def test_missing_include_reports_the_include_line(tmp_path):
    path = write(tmp_path, "exp.yaml", "name: a\npopulations: !include nope.yaml\n")
    issue = only_issue(lambda: read_yaml(path))
    assert issue == (str(path), 2, "populations", f"file not found: {tmp_path / 'nope.yaml'}")


def test_missing_file(tmp_path):
    path = tmp_path / "nope.yaml"
    assert only_issue(lambda: read_yaml(path)) == (str(path), None, "", "file not found")


def test_include_cycle(tmp_path):
    a = write(tmp_path, "a.yaml", "x: !include b.yaml\n")
    b = write(tmp_path, "b.yaml", "y:\n  z: !include a.yaml\n")
    issue = only_issue(lambda: read_yaml(a))
    assert issue[:3] == (str(b), 2, "x.y.z")
    assert issue.message == f"include cycle: {a} -> {b} -> {a}"


def test_duplicate_key_reports_both_lines(tmp_path):
    path = write(tmp_path, "exp.yaml", EXPERIMENT + "seed: 4\n")
    assert only_issue(lambda: read_yaml(path)) == (
        str(path), 16, "seed", "duplicate key (first defined on line 2)")


def test_non_string_key(tmp_path):
    path = write(tmp_path, "exp.yaml", "populations:\n  1: {n: 3}\n")
    assert only_issue(lambda: read_yaml(path)) == (
        str(path), 2, "populations", "keys must be strings, got 1 (quote it)")


def test_yaml_syntax_error(tmp_path):
    path = write(tmp_path, "exp.yaml", "name: radial\npopulations\n  GC: {n: 3}\n")
    issue = only_issue(lambda: read_yaml(path))
    assert issue[:3] == (str(path), 2, "")
    assert issue.message.startswith("invalid YAML: ")


def test_syntax_error_in_included_file(tmp_path):
    inc = write(tmp_path, "pops.yaml", "GC: {n: 3\n")
    path = write(tmp_path, "exp.yaml", "name: a\npopulations: !include pops.yaml\n")
    assert only_issue(lambda: read_yaml(path))[:2] == (str(inc), 2)


def test_extends_deep_merges_bases_in_order(tmp_path):
    write(tmp_path, "base/a.yaml", """\
        name: base
        populations:
          GC: {n: 10, neuron: poisson}
          PC: {n: 2}
        protocols: [{kind: babble}]
        """)
    write(tmp_path, "base/b.yaml", """\
        seed: 1
        populations:
          GC: {n: 20}
        """)
    path = write(tmp_path, "exp.yaml", """\
        extends: [base/a.yaml, base/b.yaml]
        seed: 2
        populations:
          PC: {n: 4}
        protocols: [{kind: reach}]
        """)
    data, smap = read_yaml(path)
    assert data == {
        "name": "base",
        "populations": {"GC": {"n": 20, "neuron": "poisson"}, "PC": {"n": 4}},
        "protocols": [{"kind": "reach"}],
        "seed": 2,
    }
    assert smap[("populations", "GC", "n")] == (str(tmp_path / "base/b.yaml"), 3)
    assert smap[("populations", "GC", "neuron")] == (str(tmp_path / "base/a.yaml"), 3)
    assert smap[("populations", "PC", "n")] == (str(path), 4)
    assert list(data) == ["name", "populations", "protocols", "seed"]


def test_extends_single_path_and_error_in_base(tmp_path):
    base = write(tmp_path, "base.yaml", "name: base\npopulations:\n  GC: {n: -1}\n")
    path = write(tmp_path, "exp.yaml", "extends: base.yaml\nseed: 2\n")
    assert only_issue(lambda: load(path, Experiment))[:3] == (str(base), 3, "populations.GC.n")


def test_missing_base(tmp_path):
    path = write(tmp_path, "exp.yaml", "extends: [nope.yaml]\n")
    assert only_issue(lambda: read_yaml(path))[:3] == (str(path), 1, "extends")


def test_overrides_nested_list_and_new_entries(tmp_path):
    path = write(tmp_path, "exp.yaml", EXPERIMENT)
    exp = load(path, Experiment, [
        "projections.GC_PC.w_init=-0.25",
        "protocols.1.n_targets=16",
        "populations.GC={n: 50, neuron: poisson}",
        "projections.GC_PC.delay_ms=[1, 2]",
        "populations.DCN.n=3",
    ])
    assert exp.projections["GC_PC"].w_init == -0.25
    assert exp.projections["GC_PC"].delay_ms == [1.0, 2.0]
    assert exp.protocols[1].n_targets == 16
    assert exp.populations["GC"] == Population(n=50, neuron="poisson")
    assert exp.populations["DCN"].n == 3
    _, smap = read_yaml(path, ["protocols.1.n_targets=16"])
    assert smap[("protocols", 1, "n_targets")] == (SET_FILE, None)
    assert smap[("protocols", 1, "kind")] == (str(path), 14)


def test_error_in_override_value_points_at_set(tmp_path):
    path = write(tmp_path, "exp.yaml", EXPERIMENT)
    issue = only_issue(lambda: load(path, Experiment, ["projections.GC_PC.w_nit=1"]))
    assert issue == (SET_FILE, None, "projections.GC_PC.w_nit",
                     "unknown field, did you mean 'w_init'?")


@pytest.mark.parametrize("override, message", [
    ("seed", "expected 'path=value', got 'seed' (no '=')"),
    ("seed.x=1", "cannot set 'x': seed is 3, not a mapping"),
    ("protocols.7.kind=reach", "index 7 out of range (protocols has 2 items)"),
    ("protocols.first.kind=reach", "protocols is a list, 'first' is not an index"),
])
def test_bad_override(tmp_path, override, message):
    path = write(tmp_path, "exp.yaml", EXPERIMENT)
    field = override.partition("=")[0]
    assert only_issue(lambda: read_yaml(path, [override])) == (SET_FILE, None, field, message)


def test_key_selects_a_section(tmp_path):
    path = write(tmp_path, "exp.yaml", EXPERIMENT.replace("    n: 4", "    n: many"))
    issue = only_issue(lambda: load(path, Population, key="populations.PC"))
    assert issue == (str(path), 6, "populations.PC.n", "expected an integer, got 'many'")
    assert only_issue(lambda: load(path, Population, key="network"))[2:] == (
        "network", "section not found")


def test_validate_data_with_hand_made_source_map():
    smap = {(): ("x.yaml", 1), ("n",): ("x.yaml", 2)}
    issue = only_issue(lambda: validate_data({"n": "a"}, smap, Population, root_file="x.yaml"))
    assert issue == ("x.yaml", 2, "n", "expected an integer, got 'a'")


def test_union_and_model_validator_messages(tmp_path):
    class Window(Strict):
        label: int | str = 0
        lo: float = 0.0
        hi: float = 1.0

        @model_validator(mode="after")
        def _ordered(self) -> Window:
            if self.lo > self.hi:
                raise ValueError("lo must not exceed hi")
            return self

    path = write(tmp_path, "w.yaml", "label: [1]\n")
    assert only_issue(lambda: load(path, Window)) == (
        str(path), 1, "label", "expected an integer or a string, got a list of 1 item")
    path = write(tmp_path, "w.yaml", "lo: 2\nhi: 1\n")
    assert only_issue(lambda: load(path, Window)) == (str(path), 1, "", "lo must not exceed hi")


def test_config_error_pickles(tmp_path):
    error = ConfigError([ConfigIssue("a.yaml", 3, "seed", "expected an integer, got 'x'")])
    again = pickle.loads(pickle.dumps(error))
    assert again.issues == error.issues
    assert str(again) == "a.yaml:3: seed: expected an integer, got 'x'"


def test_locate_issues_places_post_validation_problems(tmp_path):
    path = write(tmp_path, "exp.yaml", EXPERIMENT.replace("post: PC", "post: IO"))
    data, smap = read_yaml(path)
    problems = [(("projections", "GC_PC", "post"), "unknown population 'IO'"),
                (("projections", "GC_PC", "delay_ms"), "too long")]
    assert locate_issues(problems, data, smap, root_file=str(path)) == [
        (str(path), 10, "projections.GC_PC.post", "unknown population 'IO'"),
        (str(path), 8, "projections.GC_PC.delay_ms", "too long"),
    ]


def test_config_hash_ignores_key_order_but_not_values(tmp_path):
    a = load(write(tmp_path, "a.yaml", "name: x\npopulations: {GC: {n: 1}, PC: {n: 2}}\n"),
             Experiment)
    b = load(write(tmp_path, "b.yaml", "populations: {PC: {n: 2}, GC: {n: 1}}\nname: x\n"),
             Experiment)
    c = load(write(tmp_path, "c.yaml", "name: x\npopulations: {GC: {n: 1}, PC: {n: 3}}\n"),
             Experiment)
    assert config_hash(a) == config_hash(b) != config_hash(c)
    assert len(config_hash(a)) == 16 and int(config_hash(a), 16) >= 0


def test_dump_yaml_round_trips(tmp_path):
    exp = load(write(tmp_path, "exp.yaml", EXPERIMENT), Experiment, ["name='yes'"])
    text = dump_yaml(exp)
    assert text.index("name:") < text.index("populations:") < text.index("protocols:")
    again = load(write(tmp_path, "dumped.yaml", text), Experiment)
    assert again == exp and again.name == "yes"


def test_a_replace_mapping_is_not_merged_into_its_base(tmp_path):
    """`extends` deep-merges, except where the derived file tags a mapping `!replace`."""
    from neurocb.config.load import read_yaml

    (tmp_path / "base.yaml").write_text("a: {x: 1, y: 2}\nb: {x: 1, y: 2}\n")
    (tmp_path / "derived.yaml").write_text("extends: base.yaml\na: {z: 3}\nb: !replace {z: 3}\n")
    data, _ = read_yaml(tmp_path / "derived.yaml")
    assert data == {"a": {"x": 1, "y": 2, "z": 3}, "b": {"z": 3}}
    (tmp_path / "bad.yaml").write_text("extends: base.yaml\nb: !replace [1, 2]\n")
    with pytest.raises(Exception, match="applies to a mapping"):
        read_yaml(tmp_path / "bad.yaml")
