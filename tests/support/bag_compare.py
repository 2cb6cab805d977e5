"""Two bags compared topic by topic: payload bytes equal message by message, else the largest difference of
the decoded numbers (DDS lockstep bag vs in-process bag, tests/ros/test_launch_suite.py; a test helper,
no product path compares bags)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

from auv_msgs_py.cdr_layout import numbers

from auv_eval.bags.reading import read_raw_messages


def decoded_numbers(data: bytes, msgtype: str, skip: Iterable[str] = ()) -> list[float]:
    """Every number of a CDR payload in field order (auv_msgs_py.cdr_layout; dotted field paths in ``skip`` left out)."""
    return numbers(data, msgtype, tuple(skip))


@dataclass
class TopicComparison:
    """One topic of two bags: counts, bag times, payloads."""

    topic: str
    count_a: int
    count_b: int
    timestamps_equal: bool
    identical_payloads: int
    max_abs_difference: float  # over decoded numbers of the differing payloads (0 if all identical)

    @property
    def identical(self) -> bool:
        return self.count_a == self.count_b and self.timestamps_equal and self.identical_payloads == self.count_a


@dataclass
class BagComparison:
    """``compare_bags`` result."""

    only_in_a: list[str]
    only_in_b: list[str]
    topics: dict[str, TopicComparison]

    @property
    def identical(self) -> bool:
        return not self.only_in_a and not self.only_in_b and all(t.identical for t in self.topics.values())

    @property
    def max_abs_difference(self) -> float:
        return max((t.max_abs_difference for t in self.topics.values()), default=0.0)

    def summary(self) -> str:
        lines = [f"only in a: {self.only_in_a}", f"only in b: {self.only_in_b}"]
        for t in self.topics.values():
            lines.append(f"{t.topic}: {t.count_a} vs {t.count_b}, stamps equal {t.timestamps_equal}, "
                         f"identical {t.identical_payloads}, max |diff| {t.max_abs_difference:.3g}")
        return "\n".join(lines)


def compare_bags(a: str | Path, b: str | Path, ignore: Iterable[str] = (),
                 skip_fields: Mapping[str, Iterable[str]] | None = None) -> BagComparison:
    """Message-by-message comparison per topic (messages in bag order, i.e. by bag time).

    ``ignore``: topics left out. ``skip_fields``: {topic: dotted field paths} left out of the
    numbers compared for differing payloads (e.g. ``pose.covariance``); such messages are then not
    counted as identical unless their bytes are.
    """
    ignore = set(ignore)
    skips = {t: frozenset(f) for t, f in (skip_fields or {}).items()}
    ra = {k: v for k, v in read_raw_messages(a).items() if k not in ignore}
    rb = {k: v for k, v in read_raw_messages(b).items() if k not in ignore}
    topics: dict[str, TopicComparison] = {}
    for topic in sorted(set(ra) & set(rb)):
        ma, mb = ra[topic], rb[topic]
        same_t = list(ma.timestamps) == list(mb.timestamps)
        identical = 0
        worst = 0.0
        for x, y in zip(ma.datas, mb.datas):
            if x == y:
                identical += 1
                continue
            skip = skips.get(topic, frozenset())
            na, nb = decoded_numbers(x, ma.msgtype, skip), decoded_numbers(y, mb.msgtype, skip)
            if len(na) != len(nb):
                worst = math.inf
                continue
            for u, v in zip(na, nb):
                if not (math.isnan(u) and math.isnan(v)):
                    worst = max(worst, abs(u - v))
        topics[topic] = TopicComparison(topic, len(ma.datas), len(mb.datas), same_t, identical, worst)
    return BagComparison(sorted(set(ra) - set(rb)), sorted(set(rb) - set(ra)), topics)


__all__ = ["BagComparison", "TopicComparison", "compare_bags", "decoded_numbers"]
