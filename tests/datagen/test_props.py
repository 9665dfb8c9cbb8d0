"""What the generator adds to the scene (twin.datagen.props): looks, wall, distractor slots."""

from __future__ import annotations

import mujoco
import numpy as np

from twin.datagen import props
from twin.datagen.randomize import DISTRACTOR_KINDS, TABLE_LOOKS, WALL_LOOKS


def test_names_and_parking():
    assert props.table_material("wood") == "dg_table_wood"
    assert props.wall_material("plain") == "dg_wall_plain"
    spots = [props.distractor_parking(i) for i in range(len(DISTRACTOR_KINDS))]
    assert len(set(spots)) == len(spots) and all(z < 0 for _, _, z in spots)  # under the table


def test_textures_are_seeded_images():
    look = next(look for look in TABLE_LOOKS if look != "plain")
    a, b = props.texture(look, seed=0), props.texture(look, seed=0)
    assert a.shape[:2] == (props.TEXTURE_PX, props.TEXTURE_PX) and a.dtype == np.uint8
    assert np.array_equal(a, b) and a.std() > 1.0  # the same pattern, and a pattern


def test_add_props_compiles_with_every_look_and_slot():
    spec = mujoco.MjSpec()
    props.add_props(spec)
    model = spec.compile()
    for look in TABLE_LOOKS:
        assert model.mat(props.table_material(look)).id >= 0
    for look in WALL_LOOKS:
        assert model.mat(props.wall_material(look)).id >= 0
    assert model.geom("dg_wall").id >= 0
    for slot in range(len(DISTRACTOR_KINDS)):
        body = model.body(props.distractor_name(slot))
        assert np.allclose(body.pos, props.distractor_parking(slot))


def test_the_table_top_is_drawn_after_the_board_pieces_and_arm(pool_scene):
    m = pool_scene.model
    table = m.geom("table").id
    later = [m.geom("board").id] + [g for g in range(m.ngeom)
                                    if m.geom(g).name.endswith("_visual")]
    assert all(table > g for g in later)
    body = m.geom_bodyid[table]
    assert m.body(body).name == props.TABLE_BODY and m.body_weldid[body] == 0  # fixed in place
    np.testing.assert_allclose(pool_scene.data.geom_xpos[table][2] + m.geom_size[table][2], 0.0)
