"""The tiny budgets the end-to-end tests run the pipelines on (seconds, not minutes): radial and
deformable."""

TINY = ["babble.n_targets=6", "radial.directions=2", "radial.test_repetitions=1", "radial.train_repetitions=1",
        "reach.timeout_s=0.5", "robot.camera.mode=ideal", "cb.soa_iterations=200"]

DEFORMABLE_TINY = ["babble.n_targets=12", "deformable.targets=3", "deformable.min_spacing_m=0.01",
                   "deformable.margin_m=0.02", "deformable.train_passes=1", "reach.timeout_s=1",
                   "robot.camera.mode=ideal", "cb.soa_iterations=200"]
