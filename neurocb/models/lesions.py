"""Lesions of the cerebellum by cell type: the paper's "effect of the additional features".

Each lesion is applied to the network config before the cerebellum is built and trained, so the
network develops without the lesioned part (a developmental lesion), and is then tested like the
intact one. A cell type is removed by silencing every projection it sends and receives (weight 0,
no plasticity): its neurons still integrate, but nothing reaches or leaves them, and every other
random draw of the network is unchanged. A plasticity lesion keeps the synapses at their initial
weights for good (PF frozen from the start: the untrained network). The whole-cerebellum lesion,
ṽ ≡ 0, is `models.cerebellum.LesionedCerebellum`.
"""

from __future__ import annotations

from ..config.schema import NetworkConfig

CELL_LESIONS = {
    "golgi": {"label": "Golgi cells removed", "remove": ("GgC",)},
    "basket": {"label": "basket cells removed", "remove": ("BC",)},
    "pf_plasticity": {"label": "PF plasticity frozen", "freeze": ("GC_PC",)},
    "io_dcn_plasticity": {"label": "IO→DCN plasticity frozen", "freeze": ("IO_DCN",)},
    "mf_dcn_plasticity": {"label": "MF→DCN plasticity frozen", "freeze": ("MF_DCN",)},
}
"""Lesion name (as `radial.cell_lesions` lists it) → its label in metrics and tables, the
populations it removes and/or the projections it freezes."""

LABELS = {name: spec["label"] for name, spec in CELL_LESIONS.items()}


def lesion(cfg: NetworkConfig, gated: tuple[str, ...], name: str) -> tuple[NetworkConfig, tuple[str, ...]]:
    """The network config and gated projections with lesion `name` applied."""
    if name not in CELL_LESIONS:
        raise ValueError(f"unknown lesion {name!r}: expected one of {', '.join(CELL_LESIONS)}")
    spec = CELL_LESIONS[name]
    removed = set(spec.get("remove", ()))
    frozen = set(spec.get("freeze", ()))
    for pop in removed:
        if pop not in cfg.populations:
            raise ValueError(f"lesion {name!r}: the network has no population {pop}")
    for proj in frozen:
        if proj not in cfg.projections:
            raise ValueError(f"lesion {name!r}: the network has no projection {proj}")
        if cfg.projections[proj].plasticity is None:
            raise ValueError(f"lesion {name!r}: projection {proj} is not plastic in this network, so freezing "
                             "it would change nothing")
    projections = {}
    for pname, proj in cfg.projections.items():
        update = {}
        if proj.pre in removed or proj.post in removed:
            update = {"w_init": 0.0, "plasticity": None}
        elif pname in frozen:
            update = {"plasticity": None}
        projections[pname] = proj.model_copy(update=update) if update else proj
    silenced = {p for p, proj in projections.items() if proj.plasticity is None}
    return cfg.model_copy(update={"projections": projections}), tuple(g for g in gated if g not in silenced)
