# The radial experiment with the cortex at its operating point and the climbing-fibre rule
# (configs/network/cerebellum_climbing.yaml), beside the same network with its parallel fibres
# frozen and with its MF->DCN plasticity frozen: what the cortex adds, judged by its own lesions
# (docs/cerebellum.md, "The climbing-fibre rule"). Reuses the default's babble and dm stages.
extends: radial.yaml
cerebellum: !include ../configs/network/cerebellum_climbing.yaml
radial:
  cell_lesions: [pf_plasticity, mf_dcn_plasticity]
