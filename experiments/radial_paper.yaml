# The radial experiment as the paper wires it: mossy fibres encode q and the desired direction v*
# (cerebellum_tuned.yaml's layout) and DM is fed v̂ = 2·v* − v̌ (`control_law: paper`), its error
# filter chosen from that law's linearised loop. Everything else is experiments/radial.yaml.
extends: radial.yaml
name: radial_paper
cerebellum:
  name: cerebellum_tuned
  populations:
    MF: {assemblies: !replace {q1: 10, q2: 10, vx: 10, vy: 10}}
  inputs:
    mossy:
      variables: !replace
        q1: {range: [-170, -135]}
        q2: {range: [-60, 0]}
        vx: {range: [-1, 1]}
        vy: {range: [-1, 1]}
cb:
  control_law: paper
