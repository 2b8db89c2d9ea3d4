"""Config helpers for the robot tests."""

from pathlib import Path

from neurocb.config.robot import RobotConfig

CONFIGS = Path(__file__).resolve().parents[2] / "configs" / "robot"


def load_robot(name: str, **sensors) -> RobotConfig:
    """Load configs/robot/<name>.yaml, optionally replacing sensor settings."""
    try:
        from neurocb.config.load import load
        cfg = load(CONFIGS / f"{name}.yaml", RobotConfig)
    except ImportError:
        import yaml
        cfg = RobotConfig.model_validate(yaml.safe_load((CONFIGS / f"{name}.yaml").read_text()))
    if sensors:
        cfg = cfg.model_copy(update={"sensors": cfg.sensors.model_copy(update=sensors)})
    return cfg


def with_camera(cfg: RobotConfig, **camera) -> RobotConfig:
    return cfg.model_copy(update={"camera": cfg.camera.model_copy(update=camera)})
