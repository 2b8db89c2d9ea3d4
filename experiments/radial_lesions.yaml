# The radial experiment with the lesions by cell type (models/lesions.py): each lesioned
# cerebellum is trained and tested like the intact one, inside the same Smith predictor. The name
# stays `radial`, so babbling, DM and the intact cerebellum are reused from `neurocb eval radial`.
#   neurocb eval radial experiments/radial_lesions.yaml
extends: radial.yaml
radial:
  cell_lesions: [golgi, basket, pf_plasticity, io_dcn_plasticity, mf_dcn_plasticity]
