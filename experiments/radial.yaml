# Radial (8-target star) reaching with the UR3 (SPEC §10): DM alone vs DM + cerebellum.
kind: experiment
name: radial
seed: 0
robot: !include ../configs/robot/ur3_reach.yaml
cerebellum: !include ../configs/network/cerebellum.yaml
