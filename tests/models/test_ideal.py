"""The ideal forward model and the lesions by cell type, against what they must be by construction."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from neurocb.config import load_config
from neurocb.models.cerebellum import MossyReader
from neurocb.models.ideal import LeastSquaresModel, matured_pairs
from neurocb.models.lesions import lesion

TUNED = Path(__file__).resolve().parents[2] / "configs" / "network" / "cerebellum_tuned.yaml"


def test_least_squares_recovers_a_pose_dependent_linear_map_of_the_command():
    """v = A(q)·v̂ with A linear in q is bilinear in (q, v̂): the quadratic features hold it exactly."""
    rng = np.random.default_rng(0)
    reader = MossyReader(["q1", "q2", "v_hat_x", "v_hat_y"])
    q, v_hat = rng.uniform(-1, 1, (400, 2)), rng.uniform(-1.4, 1.4, (400, 2))

    def plant(qi, vi):
        a = np.array([[0.9 + 0.1 * qi[0], -0.2], [0.25 * qi[1], 0.8]])
        return a @ vi

    x = np.array([reader({"q": a, "v_hat": b}) for a, b in zip(q, v_hat)])
    y = np.array([plant(a, b) for a, b in zip(q, v_hat)])
    model = LeastSquaresModel(reader, reader.signals)
    fit = model.fit(x, y, ridge=1e-10)
    assert fit["rms_residual"] < 1e-6
    probe = {"q": np.array([0.3, -0.5]), "v_hat": np.array([0.7, 0.2]), "v_star": np.zeros(2)}
    np.testing.assert_allclose(model.step(probe), plant(probe["q"], probe["v_hat"]), atol=1e-6)


def test_matured_pairs_align_each_input_with_the_velocity_sensed_tau_later():
    x, y = matured_pairs(np.arange(10.0)[:, None], np.column_stack((np.arange(10.0), -np.arange(10.0))), 3)
    np.testing.assert_array_equal(x[:, 0] + 3, y[:, 0])
    assert len(x) == 7


def test_removing_a_cell_type_silences_its_synapses_and_keeps_the_rest():
    cfg = load_config(TUNED)
    out, gated = lesion(cfg, ("GC_PC", "IO_DCN"), "golgi")
    for name, proj in out.projections.items():
        if "GgC" in (proj.pre, proj.post):
            assert proj.w_init == 0.0 and proj.plasticity is None
        else:
            assert proj == cfg.projections[name]
    assert gated == ("GC_PC", "IO_DCN")
    frozen, gated = lesion(cfg, ("GC_PC", "IO_DCN"), "pf_plasticity")
    assert frozen.projections["GC_PC"].plasticity is None and gated == ("IO_DCN",)
    assert frozen.projections["GC_PC"].w_init == cfg.projections["GC_PC"].w_init
    with pytest.raises(ValueError, match="golgi"):
        lesion(cfg, (), "purkinje")


def test_the_lookup_returns_the_mean_of_the_nearest_training_velocities():
    from neurocb.models.ideal import LookupModel

    reader = MossyReader(["v_hat_x", "v_hat_y"])
    x = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    y = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0], [5.0, 5.0]])
    model = LookupModel(reader, reader.signals, k=1)
    model.fit(x, y)
    np.testing.assert_array_equal(model.step({"v_hat": np.array([0.1, 0.9])}), [0.0, 2.0])


def test_the_ideal_is_the_kind_that_predicts_held_out_reaches_better(tmp_path):
    """A smooth bilinear plant: least squares wins; a plant that jumps with the command's
    direction (DM's direction-specific errors): the lookup wins. Either way it saves and loads."""
    from neurocb.models.ideal import fit_ideal, load_ideal

    rng = np.random.default_rng(2)
    reader = MossyReader(["q1", "v_hat_x", "v_hat_y"])
    reaches = [np.column_stack((rng.uniform(-1, 1, 60), rng.uniform(-1.4, 1.4, (60, 2)))) for _ in range(9)]
    smooth = [0.8 * x[:, 1:] + 0.1 * x[:, :1] for x in reaches]
    model, fit = fit_ideal(reader, reader.signals, reaches, smooth)
    assert fit["kind"] == "least_squares"
    jumpy = [np.where(x[:, 1:2] > 0, 1.0, -1.0) * np.array([[1.0, 0.5]]) for x in reaches]
    model, fit = fit_ideal(reader, reader.signals, reaches, jumpy)
    assert fit["kind"] == "lookup"
    model.save(tmp_path / "ideal.npz")
    again = load_ideal(tmp_path / "ideal.npz", reader, reader.signals)
    probe = {"q": np.array([0.2, 0.0]), "v_hat": np.array([0.7, -0.3])}
    np.testing.assert_array_equal(again.step(probe), model.step(probe))


def test_a_fit_that_predicts_held_out_reaches_worse_than_nothing_is_flagged():
    """Velocities unrelated to the inputs: every held-out prediction is noise added to noise, so
    the fit is worse than ṽ ≡ 0, and is said to be no reference; a learnable map is not."""
    from neurocb.models.ideal import fit_ideal, ill_posed_warning

    rng = np.random.default_rng(3)
    reader = MossyReader(["q1", "v_hat_x", "v_hat_y"])
    reaches = [np.column_stack((rng.uniform(-1, 1, 30), rng.uniform(-1.4, 1.4, (30, 2)))) for _ in range(4)]
    noise = [rng.normal(0.0, 1.0, (30, 2)) for _ in reaches]
    _, fit = fit_ideal(reader, reader.signals, reaches, noise)
    assert not fit["well_posed"] and min(fit["held_out_rms"].values()) > fit["silent_rms"]
    assert re.search(r"worse than predicting nothing \(RMS .* against .*\): it is no reference", ill_posed_warning(fit))
    _, fit = fit_ideal(reader, reader.signals, reaches, [0.8 * x[:, 1:] + n * 0.1 for x, n in zip(reaches, noise)])
    assert fit["well_posed"] and ill_posed_warning(fit) is None


def test_freezing_a_projection_that_does_not_learn_is_refused():
    cfg = load_config(TUNED)
    assert cfg.projections["MF_DCN"].plasticity is None
    with pytest.raises(ValueError, match="not plastic"):
        lesion(cfg, ("GC_PC", "IO_DCN"), "mf_dcn_plasticity")


def test_the_config_offers_exactly_the_lesions_the_model_defines():
    import typing

    from neurocb.config.experiment import RadialProtocol
    from neurocb.models.lesions import CELL_LESIONS

    (literal,) = typing.get_args(RadialProtocol.model_fields["cell_lesions"].annotation)
    assert set(typing.get_args(literal)) == set(CELL_LESIONS)
