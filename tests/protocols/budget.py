"""The tiny radial budget the end-to-end tests run the pipeline on (seconds, not minutes)."""

TINY = ["babble.n_targets=6", "radial.directions=2", "radial.test_repetitions=1", "radial.train_repetitions=1",
        "reach.timeout_s=0.5", "robot.camera.mode=ideal", "cb.soa_iterations=200"]
