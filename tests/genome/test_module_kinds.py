"""The table of module kinds: validation, the grid and the body all read it the same way."""

from __future__ import annotations

import numpy as np
import pytest

from tol.body import HARDWARE, build_body
from tol.genome import KINDS, GenomeError, add_module, new_genome, validate
from tol.genome.lattice import lattice
from tol.genome.modules import BACK_SLOT, BRICK, CORE, FRONT_SLOT, SLOTS, revolve_types

HANGING = [kind for kind in KINDS.values() if kind.attach_slots]


@pytest.mark.parametrize("kind", KINDS.values(), ids=lambda kind: kind.name)
def test_every_kind_is_complete(kind):
    for part in kind.parts:
        size, mass = HARDWARE.part(part)
        assert len(size) == 3 and min(size) > 0 and mass > 0
    assert set(kind.child_slots) <= set(SLOTS)
    assert set(kind.grown_orientations) <= set(kind.orientations)
    assert kind.joint is None or kind.joint in kind.parts
    assert kind.swap is None or kind.swap in KINDS
    assert not kind.attach_slots or kind.attach_slots[0] == BACK_SLOT
    assert kind in revolve_types().values()


def test_the_core_alone_is_the_root_and_has_the_camera():
    assert [kind for kind in KINDS.values() if not kind.attach_slots] == [CORE]
    assert [kind for kind in KINDS.values() if kind.camera] == [CORE]


@pytest.mark.parametrize("slot", SLOTS)
@pytest.mark.parametrize("kind", HANGING, ids=lambda kind: kind.name)
def test_children_hang_where_the_kind_says_and_one_grid_step_away(kind, slot):
    g = new_genome()
    add_module(g, "core", FRONT_SLOT, "m", kind.name)
    add_module(g, "m", slot, "child", BRICK.name)
    if slot not in kind.child_slots:
        with pytest.raises(GenomeError, match=f"not a child slot of {kind.name} 'm'"):
            validate(g)
        return
    body = build_body(g)
    cells = lattice(g)
    step = np.subtract(cells["child"].pos, cells["m"].pos)
    assert np.abs(step).sum() == 1
    child = next(b.center for b in body.boxes if b.module == "child")
    offset = child - np.mean([b.center for b in body.boxes if b.module == "m"], axis=0)
    assert np.allclose(offset / np.linalg.norm(offset), step)  # the body follows the grid
    assert body.n_hinges == sum(KINDS[g.nodes[n]["type"]].joint is not None for n in g)
