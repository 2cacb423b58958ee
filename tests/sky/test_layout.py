"""Label placement on the sky (``spacesim.sky.layout.place_one``), as the sky marks call it: greedy, in priority
order, each label with its own gap, into one list of occupied boxes."""
from __future__ import annotations

import itertools

from spacesim.sky.layout import LabelBox, place_one

Box = tuple[float, float, float, float]


def _overlap(a: Box, b: Box) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _place_all(anchors: list[tuple[float, float]], size: tuple[float, float], image: tuple[int, int],
               placed: list[Box] | None = None, gap: float = 5.0) -> list[Box | None]:
    """The marks' loop: one ``place_one`` per label, in priority order, sharing ``placed``."""
    taken: list[Box] = [] if placed is None else placed
    return [place_one(LabelBox((ax, ay), size[0], size[1], gap=gap), image, taken) for ax, ay in anchors]


def test_placement_is_greedy_by_priority() -> None:
    boxes = _place_all([(100.0, 100.0), (104.0, 100.0), (100.0, 104.0), (300.0, 100.0)], (60.0, 14.0), (400, 200))
    placed = [b for b in boxes if b is not None]
    for a, b in itertools.combinations(placed, 2):
        assert not _overlap(a, b)
    assert boxes[0] is not None and boxes[3] is not None
    assert boxes[0] == (105.0, 93.0, 165.0, 107.0)  # the first one takes the place right of its star


def test_a_crowded_point_takes_right_left_above_below_then_nothing() -> None:
    crowded = [(200.0, 100.0)] * 6
    wide = _place_all(crowded, (60.0, 14.0), (400, 200))
    # right and left of the point; above and below would overlap those (a label is wider than the gap)
    assert [b is not None for b in wide] == [True, True, False, False, False, False]
    small = _place_all(crowded, (6.0, 6.0), (400, 200))
    assert [b is not None for b in small] == [True, True, True, True, False, False]  # all four places
    assert small[:4] == [(205.0, 97.0, 211.0, 103.0), (189.0, 97.0, 195.0, 103.0),
                         (197.0, 89.0, 203.0, 95.0), (197.0, 105.0, 203.0, 111.0)]


def test_occupied_boxes_and_the_image_edge_are_avoided_and_a_refusal_changes_nothing() -> None:
    hud: list[Box] = [(100.0, 0.0, 400.0, 200.0)]  # the right of the image is taken
    box = place_one(LabelBox((100.0, 100.0), 60.0, 14.0, gap=5.0), (400, 200), hud)
    assert box == (35.0, 93.0, 95.0, 107.0)  # left of the anchor
    assert hud[-1] == box and len(hud) == 2  # appended to the occupied boxes
    edge: list[Box] = []
    assert place_one(LabelBox((2.0, 2.0), 60.0, 14.0), (40, 10), edge) is None and edge == []


def test_a_centred_label_sits_on_its_anchor_or_nowhere() -> None:
    placed: list[Box] = []
    assert place_one(LabelBox((50.0, 50.0), 20.0, 10.0, centred=True), (200, 100), placed) == (40.0, 45.0, 60.0, 55.0)
    # no other place is tried for a centred label
    assert place_one(LabelBox((52.0, 50.0), 20.0, 10.0, centred=True), (200, 100), placed) is None
    assert len(placed) == 1
