"""`neurocb report`: every figure of a radial experiment worth comparing with the paper's, from
its runs' artefacts, into one folder with a Markdown index (docs/model.md §10).

From the radial run and the runs it was made from (found by stage key beside it, like
`radial_report`): MF and GC rasters with and without Golgi inhibition and the Purkinje cells'
phase portrait and rates (a training reach replayed through the trained network, `replay`),
e_pred over training, IO and DCN mean rates over training (`rates`, per repetition), the radial
star at the start, middle and end of training and in the test (every condition), the test per
phase (`report`: a reach's raster and rates, every reach's distance to target), the population
rates beside the paper's and biology's (`reference`), and, where the experiment's runs folder
holds optimiser studies, their progress; and, where the runs root beside the experiment's folder
holds a completed deformable experiment (`deformable/`), its centroid's distance to each target
over time and its paths over the camera image (`deformable_report`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..runs.atomic import atomic_write_text, save_figure

INDEX = "index.md"
REPLAYED_MS = 100
"""Span of the phase portrait (ms): a few Purkinje spikes, so that each loop can be followed."""


class ReportError(ValueError):
    """A target that names no radial run (the message says which path and what was expected)."""


@dataclass
class Figure:
    """One figure of the report: its file in the folder, a heading and what it shows."""

    file: str
    heading: str
    caption: str


def _info(run: Path) -> dict:
    from ..runs import peek_run

    return peek_run(run)


def newest_radial(folder: Path, stage: str = "radial") -> Path | None:
    """The newest completed run of `stage` (a radial test) in an experiment's runs folder."""
    runs = [r for r in folder.iterdir() if r.is_dir() and _info(r).get("stage") == stage
            and _info(r).get("status") == "completed"] if folder.is_dir() else []
    return max(runs, key=lambda r: (_info(r).get("start_time") or "", r.name), default=None)


def find_radial_run(target: str | Path, runs_dir: str | Path | None = None) -> Path:
    """The radial run `target` names: a radial run directory, an experiment's runs folder
    (its newest completed radial run), or an experiment YAML (its runs folder under `runs_dir`;
    a config that is not a valid experiment raises `config.ConfigError`)."""
    from ..runs import default_runs_root

    path = Path(target)
    if path.is_file() and path.suffix in (".yaml", ".yml"):
        from ..config import ExperimentConfig, load_config

        name = load_config(path, expect=ExperimentConfig).name
        folder = (Path(runs_dir) if runs_dir is not None else default_runs_root()) / name
        found = newest_radial(folder)
        if found is None:
            raise ReportError(f"{folder}: no completed radial run of experiment {name!r} "
                              f"(run `neurocb eval radial {path}` first)")
        return found
    if not path.is_dir():
        raise ReportError(f"{path}: no such run directory, experiment runs folder or experiment YAML")
    info = _info(path)
    if info:
        if info.get("stage") != "radial":
            raise ReportError(f"{path}: a {info.get('stage') or info.get('name')!r} run; the report needs a radial "
                              "run (or its experiment's runs folder)")
        return path
    found = newest_radial(path)
    if found is None:
        raise ReportError(f"{path}: no completed radial run in this folder (expected runs/<experiment>/ or a "
                          "radial run directory)")
    return found


def optimiser_studies(folder: Path) -> dict[str, Path]:
    """The newest run of each optimiser stage (``optimise-<layer>``) in an experiment's runs folder."""
    from ..optimise.study import TRIALS_LOG

    newest: dict[str, tuple[str, Path]] = {}
    for run in sorted(folder.iterdir()) if folder.is_dir() else ():
        stage = str(_info(run).get("stage") or "")
        if stage.startswith("optimise-") and (run / TRIALS_LOG).is_file():
            key = (_info(run).get("start_time") or "", run.name)
            if stage not in newest or key > newest[stage][0]:
                newest[stage] = (key, run)
    return {stage: run for stage, (_, run) in sorted(newest.items())}


def _save(fig, path: Path, figures: list[Figure], heading: str, caption: str) -> None:
    save_figure(fig, path, dpi=130)
    figures.append(Figure(path.name, heading, caption))


def write_report(target: str | Path, out: str | Path, runs_dir: str | Path | None = None) -> Path:
    """Write the report of the radial run `target` names (`find_radial_run`) into `out`; return
    the index's path."""
    import matplotlib

    matplotlib.use("Agg")
    from ..config import load_config
    from . import plots
    from .phases import training_reaches
    from .radial_report import upstream_run, write_radial_figures
    from .rates import rates_over, recorded_spans
    from .replay import replay
    from .report import figures_from_data, load_run_data, measured_rates

    from ..runs import readable_run

    radial = find_radial_run(target, runs_dir)
    metrics = readable_run(radial, completed=True)["metrics"]
    cb_dir = upstream_run(radial, "cb", metrics["cb_key"])
    readable_run(cb_dir, completed=True)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    experiment = load_config(cb_dir / "config.yaml")
    figures: list[Figure] = []
    reps = len(metrics["e_pred_by_training_repetition_deg"])
    directions = len(metrics["targets_m"])

    # Golgi, PC: a reach at the end of training replayed through the trained network
    with_golgi = replay(experiment, cb_dir, 0, reps - 1, golgi=True)
    without = replay(experiment, cb_dir, 0, reps - 1, golgi=False)
    replayed = (f"the end of training's reach to 0° (repetition {reps}) replayed through the trained network, "
                f"learning off, olive silent ({with_golgi.seconds:.2f} s)")
    _save(plots.rasters_compared({"with Golgi inhibition": with_golgi.spikes,
                                  "Golgi→GC weights set to 0": without.spikes},
                                 with_golgi.sizes, ("MF", "GC"), with_golgi.seconds,
                                 assemblies=with_golgi.assemblies, title="Mossy fibres and granule cells, "
                                 "with and without Golgi inhibition"),
          out / "mf_gc_golgi.png", figures, "MF and GC with and without Golgi inhibition",
          f"{replayed[0].upper()}{replayed[1:]}, once as trained and once with every Golgi→granule weight 0. The mossy fibres are the "
          "same in both (Golgi cells inhibit granule cells only); the label of each panel gives its mean rate.")
    steps = min(REPLAYED_MS, len(with_golgi.v))
    pc_names = list(with_golgi.assemblies["PC"])[:1]
    first = [with_golgi.assemblies["PC"][name][0] for name in pc_names]
    _save(plots.phase_portrait(with_golgi.v[:steps, first], with_golgi.u[:steps, first],
                               labels=[f"PC {name} (neuron {i})" for name, i in zip(pc_names, first)],
                               b=with_golgi.pc_b, marker=".", title=f"Purkinje phase portrait, first {steps} ms"),
          out / "pc_phase_portrait.png", figures, "Purkinje cells: phase portrait (v, u)",
          f"The first neuron of the PC assembly x+ over the first {steps} ms of {replayed}, one dot per 1 ms step (the "
          "simulator's); nullclines for zero input current (docs/model.md §2); the line breaks at each spike's reset. "
          "Long straight strokes are single steps: a volley of basket-cell inhibition moves v by tens of mV in one "
          "step.")
    from .report import window_rates

    t_pc, n_pc = with_golgi.spikes["PC"]
    edges, per_neuron = window_rates(t_pc, n_pc, with_golgi.sizes["PC"], 0.0, with_golgi.seconds, 0.01)
    series = {f"PC {name}": per_neuron[:, lo:hi].mean(axis=1) for name, (lo, hi) in with_golgi.assemblies["PC"].items()}
    _save(plots.population_rates(edges, series, smooth_s=0.05, references={k: "PC" for k in series},
                                 title="Purkinje cells' rates per assembly"),
          out / "pc_rates.png", figures, "Purkinje cells: rates",
          f"Each PC assembly's mean rate in 10 ms windows, averaged over 50 ms, during {replayed}, beside the "
          "paper's simple-spike rate and the biology it cites.")

    # over training: e_pred, IO and DCN
    for path in write_radial_figures(radial, out):
        heading, caption = _RADIAL_CAPTIONS[path.name]
        figures.append(Figure(path.name, heading, caption))
    cb_log = cb_dir / "log.mcap"
    spans = recorded_spans(cb_log, "DCN")
    reaches = training_reaches(cb_dir, spans)
    from ..runs import spike_raster

    spikes = {p: spike_raster(cb_log, p) for p in ("IO", "DCN")}
    sizes = {p: experiment.cerebellum.populations[p].N for p in spikes}
    per_rep = [rates_over(spikes, sizes, np.array([(r.start_s, r.end_s) for r in reaches if r.repetition == k]))
               for k in range(reps)]
    test_rates = metrics["rates"]["cerebellum_test"]
    _save(plots.rates_over_training(np.arange(1, reps + 1), {p: [r[p]["mean_hz"] for r in per_rep] for p in spikes},
                                    "training repetition (one reach per direction)",
                                    test={p: test_rates[p]["mean_hz"] for p in spikes},
                                    title="Inferior olive and deep nuclei over training"),
          out / "io_dcn_rates.png", figures, "IO and DCN mean rates over training",
          f"Each population's mean rate over the network time of each training repetition ({directions} reaches), "
          "and during the DM + CB test (dash-dot), read from the training and test logs.")

    # the test per phase (a reach's raster and rates, every reach's distance to target)
    data = load_run_data(radial)
    names = {"raster_dm-cb.png": ("The test: a DM + CB reach, every population", "The first DM + CB test reach's "
                                  "spikes, from the test's log."),
             "rates_over_time_dm-cb.png": ("The test: rates over a DM + CB reach", "The same reach's population "
                                           "rates over time, beside the paper's and biology's."),
             "distance_to_target.png": ("The test: distance to target, per condition", "Every test reach of every "
                                        "condition, coloured by direction.")}
    for path in figures_from_data(data, out):
        heading, caption = names.get(path.name, (path.stem, ""))
        figures.append(Figure(path.name, heading, caption))
    measured = measured_rates(data)

    studies = optimiser_studies(radial.parent)
    if studies:
        from ..optimise.study import TRIALS_LOG, StudyError, read_log

        progress, damaged = {}, []
        for stage, run in studies.items():
            try:
                records = read_log(run / TRIALS_LOG)
            except StudyError:
                damaged.append(run.name)
                continue
            progress[stage] = ([r["tid"] for r in records], [r.get("loss") for r in records])
        left_out = f" Left out, their trial logs damaged: {', '.join(damaged)}." if damaged else ""
        if progress:
            _save(plots.optimiser_progress(progress), out / "optimiser_progress.png", figures,
                  "The optimiser's progress", "Each trial's loss and the best so far, per stage, from the newest "
                  f"study of each stage in {radial.parent.name}/ ({', '.join(r.name for r in studies.values() if r.name not in damaged)})."
                  + left_out)

    deformable = newest_radial(radial.parent.parent / DEFORMABLE_EXPERIMENT, "deformable")
    if deformable is not None:
        from .deformable_report import write_deformable_figures

        written = write_deformable_figures(deformable, out / DEFORMABLE_EXPERIMENT)
        for path, (heading, caption) in zip(written, _DEFORMABLE_CAPTIONS):
            figures.append(Figure(f"{DEFORMABLE_EXPERIMENT}/{path.name}", heading,
                                  caption.format(run=f"{deformable.parent.name}/{deformable.name}")))

    index = out / INDEX
    atomic_write_text(index, _index(radial, cb_dir, figures, measured, bool(studies), deformable is not None))
    return index


DEFORMABLE_EXPERIMENT = "deformable"
"""The folder, beside the radial experiment's, whose newest deformable test the report draws."""
_DEFORMABLE_CAPTIONS = (
    ("Deformable object: the centroid's distance to each target",
     "The deformable test ({run}): per condition, the distance from the camera's centroid of the cord to each of "
     "the 10 targets, visited one after another, over the time since that target was set; the success tolerance "
     "dashed (the paper's figure)."),
    ("Deformable object: the centroid's paths over the camera image",
     "The deformable test ({run}): DM alone and DM + CB, the centroid as the camera saw it, over the camera's "
     "image at the start; the numbered targets and the reachable set they were drawn from."),
    ("Deformable object: rates beside the paper's and biology's",
     "The deformable test ({run}): the cerebellum's rates over every DM + CB test reach (the window in the title)."),
)

_RADIAL_CAPTIONS = {
    "radial_training.png": ("The radial star over training", "Desired paths blue, DM alone black (the test's), "
                            "DM + CB red at the start, middle and end of training, as in the paper's figure."),
    "radial_test.png": ("The radial star in the test", "The first repetition of each direction, per condition: "
                        "DM alone, DM + CB, the cerebellum lesioned (ṽ ≡ 0) and the ideal forward model."),
    "e_pred.png": ("e_pred over training", "The mean angle between the cerebellum's prediction and the velocity "
                   "then sensed, per training repetition."),
    "rates_vs_paper.png": ("Population rates beside the paper's and biology's", "Mean and busiest neuron over "
                           "every DM + CB test reach (the window in the title), on a log axis."),
    "predictions.png": ("Prediction against the sensed velocity", "What the forward model predicted, drawn τ cycles "
                        "later where it is compared, against what the camera then sensed (0° and 180° reaches)."),
}


def _index(radial: Path, cb_dir: Path, figures: list[Figure], measured, optimised: bool, deformable: bool) -> str:
    from .plots import rate_table_vs_paper

    lines = [f"# Report of {radial.parent.name}/{radial.name}", "",
             "Written by `neurocb report` from the run's artefacts (the radial test's `metrics.json`, `radial.npz`, "
             f"`log.mcap`, and the training run `{cb_dir.name}` it was made from); the figures to compare with the "
             "paper's (docs/model.md §10 lists them).", "",
             f"Firing rates over {measured.stated()}, beside the paper's (the rates metrics.json holds):", "",
             "| population | ours | paper's model | biology cited |", "|---|---|---|---|"]
    lines += [f"| {r.population} | {r.ours} | {r.paper} | {r.biology} |" for r in rate_table_vs_paper(measured.rates)]
    lines.append("")
    for f in figures:
        lines += [f"## {f.heading}", "", f"![{f.heading}]({f.file})", "", f.caption, ""]
    if not optimised:
        lines += ["## The optimiser's progress", "",
                  f"No optimiser study in {radial.parent.name}/ (`neurocb optimise` writes them there).", ""]
    if not deformable:
        lines += ["## Deformable object: the centroid's distance to target", "",
                  f"No completed deformable test in {DEFORMABLE_EXPERIMENT}/ beside {radial.parent.name}/ "
                  "(`neurocb eval deformable` writes one there).", ""]
    return "\n".join(lines)
