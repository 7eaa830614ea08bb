"""The tabletop as the camera sees it: one fixed top-down view, shared by the renderer (to draw) and the
factory calibration (to know what to expect), so both agree on colours, sizes and fixtures.

Geometry is given for a 640×480 reference frame and scaled to any other size.  Colours are RGB as people
write them; OpenCV frames are BGR.  The pink hue sits next to 180 on OpenCV's 0–180 hue circle, so a pink
colour model has to wrap around; the hand's skin and the button's light have hues of their own.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..domains.tabletop import OBJECTS

REFERENCE_SIZE = (640, 480)

TABLE_RGB = (182, 184, 178)        # neutral grey, so its hue is meaningless and its saturation low
EDGE_RGB = (38, 38, 42)            # the dark rim every object has; it separates a stacked block from its base
HOOK_RGB = (70, 70, 76)
SOCKET_RGB = (120, 120, 126)
SKIN_RGB = (225, 175, 140)
LIT_RGB = (240, 250, 70)


@dataclass(frozen=True)
class ObjectLook:
    """How one object is drawn: its colour class, RGB colour, shape and outer size in reference pixels."""

    name: str
    colour: str          # colour class: blue, green or pink
    rgb: tuple[int, int, int]
    shape: str           # "square" or "disc"
    size: float          # side of a square or diameter of a disc


BLUE_RGB, GREEN_RGB, PINK_RGB, BUTTON_RGB = (40, 90, 210), (40, 165, 70), (240, 55, 85), (200, 40, 70)

LOOKS = {look.name: look for look in (
    ObjectLook("BlueBlock1", "blue", BLUE_RGB, "square", 48),
    ObjectLook("BlueBlock2", "blue", BLUE_RGB, "square", 26),
    ObjectLook("BlueBlock3", "blue", BLUE_RGB, "square", 72),
    ObjectLook("GreenSquare", "green", GREEN_RGB, "square", 44),
    ObjectLook("GreenCircle", "green", GREEN_RGB, "disc", 40),
    ObjectLook("PinkSquare", "pink", PINK_RGB, "square", 52),
    ObjectLook("PinkButton", "pink", BUTTON_RGB, "disc", 32),
)}
assert tuple(LOOKS) == OBJECTS

EDGE_WIDTH = 4.0          # reference pixels of dark rim (never under 3 pixels, so blur cannot bridge it)
STACK_OFFSET = (-1.5, -2.0)  # a block on another is drawn nearer the camera: shifted up-left
LIT_DIAMETER = 10.0
HOOK = (565.0, 120.0)     # where a hung shape hangs
HOOK_DROP = 30.0          # from the hook's knob down to that point
KNOB_DIAMETER = 16.0
BUTTON = (565.0, 370.0)   # centre of the button, fixed to the table
SOCKET_DIAMETER = 36.0
SPOTS = tuple((float(x), float(y)) for y in (70, 170, 270, 370) for x in (70, 170, 270, 370, 470))
PALM_AXES = (30.0, 36.0)  # half-axes of the palm ellipse
ARM_WIDTH = 40.0


@dataclass(frozen=True)
class Frame:
    """A frame size and its scale against the reference frame."""

    width: int = REFERENCE_SIZE[0]
    height: int = REFERENCE_SIZE[1]

    def __post_init__(self):
        if self.width < 160 or self.height < 120:
            raise ValueError(f"frame {self.width}×{self.height} is too small (at least 160×120)")

    @property
    def scale(self) -> float:
        return min(self.width / REFERENCE_SIZE[0], self.height / REFERENCE_SIZE[1])

    def point(self, xy) -> tuple[float, float]:
        return xy[0] * self.width / REFERENCE_SIZE[0], xy[1] * self.height / REFERENCE_SIZE[1]

    def length(self, pixels: float) -> float:
        return pixels * self.scale


def bgr(rgb) -> tuple[int, int, int]:
    return int(rgb[2]), int(rgb[1]), int(rgb[0])
