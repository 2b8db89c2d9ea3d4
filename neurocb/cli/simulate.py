"""`neurocb simulate NETWORK.yaml`: a network on its own inputs, per-population rates, a run directory."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..config import NetworkConfig, config_hash, dump_yaml
from .common import BackendOption, RunsDirOption, SetOption, fail, interrupted_status, load, out, parse_duration_ms, progress, with_seed
from .tables import population_rates


def simulate(config: Path = typer.Argument(..., help="A network config (kind: network)."),
             duration: str = typer.Option("10s", "--duration", "-d", help="Simulated time, e.g. 10s or 500ms."),
             overrides: Optional[list[str]] = SetOption,
             seed: Optional[int] = typer.Option(None, help="Override the config's seed."),
             backend: str = BackendOption,
             name: str = typer.Option("simulate", help="Run name (the folder's suffix)."),
             runs_dir: Optional[Path] = RunsDirOption,
             mcap: bool = typer.Option(True, help="Write spikes and rates to log.mcap.")) -> None:
    """Run a network on its own inputs; print per-population firing rates; write a run directory."""
    from ..protocols.simulate import simulate as run_simulation
    from ..names import RUN_NAME, name_rule
    from ..runs import start_run
    from ..snn import NetworkTooLarge, SimulationError
    from ..snn.size import check_size

    duration_ms = parse_duration_ms(duration)
    if not RUN_NAME.fullmatch(name):
        fail(f"--name {name!r}: expected {name_rule(RUN_NAME.pattern)}")
    cfg: NetworkConfig = load(config, with_seed(overrides, seed), expect=NetworkConfig)
    try:
        check_size(cfg)
    except NetworkTooLarge as exc:
        fail(f"{config}: {exc}")
    try:
        with start_run(cfg.name, name, config_yaml=dump_yaml(cfg), config_hash=config_hash(cfg),
                       seeds={"network": cfg.seed}, root=runs_dir, mcap=mcap, stage="simulate",
                       metadata={"command": "simulate", "duration_ms": duration_ms}) as run:
            out.print(f"run directory: {run.path}", markup=False, highlight=False)
            with progress() as bar:
                task = bar.add_task(f"simulating {cfg.name}", total=duration_ms)
                metrics = run_simulation(cfg, duration_ms, logger=run.log, backend=backend,
                                         progress=lambda n: bar.advance(task, n))
            run.write_metrics(metrics)
    except SimulationError as exc:
        fail(f"simulation failed: {exc}", 1)
    except KeyboardInterrupt as exc:
        fail("interrupted: the run directory is marked interrupted and its log is readable", interrupted_status(exc))
    out.print(population_rates(metrics["populations"], f"{cfg.name}: {metrics['duration_s']:g} s simulated"))
    out.print(f"{metrics['neurons']} neurons, {metrics['synapses']} synapses, backend {metrics['backend']}: "
              f"{metrics['run_wall_s']:.2f} s wall, {metrics['realtime_factor']:.1f}× real time",
              markup=False, highlight=False)


def register(app: typer.Typer) -> None:
    """Add the `simulate` command to `app`."""
    app.command()(simulate)
