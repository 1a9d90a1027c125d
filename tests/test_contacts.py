import itertools

import mujoco

from tactile_tutorial.touch.contacts import affinity_allows, contact_pairs


def test_affinity_rule_truth_table():
    assert affinity_allows(1, 1, 1, 1)
    assert not affinity_allows(1, 0, 1, 0)
    assert affinity_allows(1, 0, 0, 1)  # A's type meets B's affinity
    assert affinity_allows(0, 2, 2, 0)  # B's type meets A's affinity
    assert not affinity_allows(2, 4, 1, 1)


def test_rule_predicts_mujoco_contacts_for_every_bit_pattern():
    masks = [(1, 1), (1, 0), (0, 1), (2, 1), (1, 2), (0, 0)]
    for (ta, aa), (tb, ab) in itertools.product(masks, repeat=2):
        xml = f"""<mujoco><worldbody>
          <body name="a"><freejoint/><geom name="a" size=".01" contype="{ta}" conaffinity="{aa}"/></body>
          <body name="b" pos=".015 0 0"><freejoint/><geom name="b" size=".01" contype="{tb}" conaffinity="{ab}"/>
          </body></worldbody></mujoco>"""
        model = mujoco.MjModel.from_xml_string(xml)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        touching = frozenset({"a", "b"}) in contact_pairs(model, data)
        assert touching == affinity_allows(ta, aa, tb, ab), (ta, aa, tb, ab)
