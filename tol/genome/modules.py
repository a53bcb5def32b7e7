"""Module types and their attachment rules (the genetic alphabet).

Slots follow Revolve: 0 = back, 1 = front, 2 = left, 3 = right, seen from the module
looking away from its parent. A core has four free slots; a brick hangs from its slot 0,
so children attach at 1, 2 or 3; a hinge has one child slot, 1, at its far end.
"""

CORE = "core"
BRICK = "brick"
HINGE = "hinge"
MODULE_TYPES = (CORE, BRICK, HINGE)

BACK, FRONT, LEFT, RIGHT = 0, 1, 2, 3
SLOT_NAMES = {BACK: "back", FRONT: "front", LEFT: "left", RIGHT: "right"}

CHILD_SLOTS: dict[str, tuple[int, ...]] = {
    CORE: (BACK, FRONT, LEFT, RIGHT),
    BRICK: (FRONT, LEFT, RIGHT),
    HINGE: (FRONT,),
}

ORIENTATIONS = (0, 90, 180, 270)

DEFAULT_CAMERA_SLOT = FRONT
DEFAULT_MAX_MODULES = 40
