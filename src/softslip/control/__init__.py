"""Drives of the finger: the paper's slip controller, open-loop torques, and desired paths."""

from .base import ConstantTorque, Drive, DriveOutput
from .controller import Gains, SlipController
from .paths import CirclePath, EllipsePath, LinePath, Path

__all__ = [
    "CirclePath",
    "ConstantTorque",
    "Drive",
    "DriveOutput",
    "EllipsePath",
    "Gains",
    "LinePath",
    "Path",
    "SlipController",
]
